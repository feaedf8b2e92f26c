// The one Catch2 main of the C++ test binary (mvltl_tests); test files only hold TEST_CASEs.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
