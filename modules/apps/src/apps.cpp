// SPDX-License-Identifier: AGPL-3.0-or-later
// Placeholder translation unit until the apps issue lands.
namespace dihedra::apps {}
