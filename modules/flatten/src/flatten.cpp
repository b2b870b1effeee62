// SPDX-License-Identifier: AGPL-3.0-or-later
// Placeholder translation unit until the flatten issue lands.
namespace dihedra::flatten {}
