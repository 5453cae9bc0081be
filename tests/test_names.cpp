// ctest registers each test case by name through CMake lists, where ";" separates items and
// "[" ... "]" suspends the separation: a name with either silently merges or drops tests.
#include <catch2/catch.hpp>

TEST_CASE("test case names are safe for ctest registration", "[meta]") {
  for (const auto& test : Catch::getRegistryHub().getTestCaseRegistry().getAllTests()) {
    const std::string& name = test.getTestCaseInfo().name;
    INFO(name);
    CHECK(name.find_first_of(";[]") == std::string::npos);
    CHECK(name.front() != ' ');
  }
}
