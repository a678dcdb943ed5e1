#include "forestinv/segment/network_backend.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::segment {
namespace {

using forestinv::testing::ScratchDir;

// Whether libtorch is mapped into this process.
bool TorchMapped() {
  std::ifstream maps("/proc/self/maps");
  const std::string text((std::istreambuf_iterator<char>(maps)), std::istreambuf_iterator<char>());
  return text.find("libtorch") != std::string::npos;
}

class NetworkBackendTest : public ::testing::Test {
 protected:
  // Each case runs in a freshly started copy of this binary, so a plugin
  // loaded by another case does not hide what this one checks.
  void SetUp() override { GTEST_FLAG_SET(death_test_style, "threadsafe"); }
};

TEST_F(NetworkBackendTest, TorchIsLoadedOnlyWhenANetworkIsAskedFor) {
  EXPECT_EXIT(
      {
        if (TorchMapped()) std::exit(2);  // linked in: every process pays its start-up
        TorchBackend();
        std::exit(TorchMapped() ? 0 : 3);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST_F(NetworkBackendTest, ADamagedPluginIsAClearError) {
  ScratchDir dir;
  std::ofstream(dir / kNetworkPluginFile) << "not a shared library\n";
  const std::string folder = dir.path().string();
  EXPECT_EXIT(
      {
        setenv("FORESTINV_PLUGIN_DIR", folder.c_str(), 1);
        try {
          TorchBackend();
        } catch (const Error& e) {
          std::cerr << e.what() << "\n";
          std::exit(1);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(1), "libforestinv_torch.so: cannot load the plugin for the range-image network");
}

}  // namespace
}  // namespace forestinv::segment
