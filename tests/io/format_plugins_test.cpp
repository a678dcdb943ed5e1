// GDAL and PCL are plugins (io/gdal_backend.hpp, io/pcl_backend.hpp): a
// process maps them only when it reads or writes what needs them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/core/plugin.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/crs.hpp"
#include "forestinv/io/gdal_backend.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/pcl_backend.hpp"
#include "forestinv/io/png.hpp"  // WritePng: a PNG needs no plugin
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;

// Whether a library whose file name contains `name` is mapped into this process.
bool Mapped(const std::string& name) {
  std::ifstream maps("/proc/self/maps");
  const std::string text((std::istreambuf_iterator<char>(maps)), std::istreambuf_iterator<char>());
  return text.find(name) != std::string::npos;
}

class FormatPluginsTest : public ::testing::Test {
 protected:
  // Each case runs in a freshly started copy of this binary, so a plugin
  // loaded by another case does not hide what this one checks.
  void SetUp() override { GTEST_FLAG_SET(death_test_style, "threadsafe"); }
};

// 0 when GDAL is mapped only once a raster is written; the step that failed otherwise.
int GdalMappedOnlyForRasters(const ScratchDir& dir) {
  // Linked in, every process would pay its start-up; imgcodecs pulls GDAL in too.
  if (Mapped("libgdal") || Mapped("libopencv_imgcodecs")) return 2;
  PointCloud cloud;
  cloud.xyz = {{1, 2, 3}, {4, 5, 6}};
  WritePcd(dir / "c.pcd", cloud);
  if (ReadPcd(dir / "c.pcd").size() != 2) return 3;
  WritePng(dir / "c.png", 2, 1, 1, {0, 255});
  if (!CrsWktOfEpsg(0).empty() || EpsgOfCrsWkt("") != 0) return 4;  // a local frame needs no GDAL
  if (Mapped("libgdal") || Mapped("libpcl_io")) return 5;            // binary PCD: the own reader
  WriteGeoTiff(dir / "r.tif", Raster(2, 2, 0.0, 2.0, 1.0, 1.5f));
  if (!Mapped("libgdal")) return 6;
  return ReadGeoTiff(dir / "r.tif").At(1, 1) == 1.5f ? 0 : 7;
}

TEST_F(FormatPluginsTest, GdalIsLoadedOnlyForRastersAndCoordinateSystems) {
  ScratchDir dir;
  EXPECT_EXIT(std::exit(GdalMappedOnlyForRasters(dir)), ::testing::ExitedWithCode(0), "");
}

TEST_F(FormatPluginsTest, PclIsLoadedOnlyForFilesTheOwnReaderLeavesToIt) {
  ScratchDir dir;
  const std::string ascii = dir / "a.pcd";
  std::ofstream(ascii) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                          "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_EXIT(
      {
        if (Mapped("libpcl_io")) std::exit(2);
        const PointCloud c = ReadPcd(ascii);
        if (c.size() != 1 || c.xyz[0] != Eigen::Vector3d(1, 2, 3)) std::exit(3);
        std::exit(Mapped("libpcl_io") && !Mapped("libgdal") ? 0 : 4);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST_F(FormatPluginsTest, ADamagedPluginIsAClearError) {
  ScratchDir dir;
  const std::string folder = dir.path().string(), tif = dir / "r.tif";
  std::ofstream(dir / kGdalPluginFile) << "not a shared library\n";
  EXPECT_EXIT(
      {
        setenv("FORESTINV_PLUGIN_DIR", folder.c_str(), 1);  // looked in first
        try {
          WriteGeoTiff(tif, Raster(1, 1, 0, 1, 1, 0.0f));
        } catch (const Error& e) {
          std::cerr << e.what() << "\n";
          std::exit(1);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(1),
      "libforestinv_gdal.so: cannot load the plugin for GeoTIFF rasters and coordinate systems \\(GDAL\\)");
}

TEST(PluginTest, AMissingPluginNamesTheFileAndEveryFolderLookedIn) {
  try {
    LoadPlugin("libforestinv_absent.so", "entry", 1, "testing");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("testing needs libforestinv_absent.so (built with forestinv) and it is not in: ", 0), 0u)
        << what;
    EXPECT_NE(what.find(PluginSearchPath()), std::string::npos) << what;
    EXPECT_NE(what.find("FORESTINV_PLUGIN_DIR"), std::string::npos) << what;
  }
}

TEST(PluginTest, APluginOfAnotherBuildOrNoPluginAtAllIsRefused) {
  try {
    LoadPlugin(kGdalPluginFile, kGdalBackendEntry, kGdalBackendAbi + 1, "testing");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("libforestinv_gdal.so: plugin from another forestinv build"), std::string::npos)
        << e.what();
  }
  try {
    LoadPlugin(kPclPluginFile, kGdalBackendEntry, kGdalBackendAbi, "testing");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("libforestinv_pcl.so: not a forestinv plugin (no forestinv_gdal_backend)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NE(LoadPlugin(kPclPluginFile, kPclBackendEntry, kPclBackendAbi, "testing"), nullptr);
}

}  // namespace
}  // namespace forestinv::io
