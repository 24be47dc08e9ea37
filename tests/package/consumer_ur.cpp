// Links toothprep::ur (the UR driver component) from an installed package.
#include <toothprep/version.hpp>

#include <cstdio>

int main() {
  std::printf("toothprep ur consumer ok (%s)\n", TOOTHPREP_VERSION_STRING);
  return 0;
}
