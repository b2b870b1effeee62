// SPDX-License-Identifier: GPL-3.0-or-later
// doctest main only.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
