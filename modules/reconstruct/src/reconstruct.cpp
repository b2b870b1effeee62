// SPDX-License-Identifier: AGPL-3.0-or-later
// Placeholder translation unit until the reconstruct issue lands.
namespace dihedra::reconstruct {}
