#include "forestinv/pipeline/sim_truth_writer.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/core/geodesy.hpp"
#include "forestinv/io/csv_writer.hpp"

namespace forestinv::pipeline {
namespace {

// Until 2026-12-24 without the last two (a folder simulated then still reads).
const std::vector<std::string> kTreeColumns = {
    "tree_id", "x_m",     "y_m",      "z_base_m", "dbh_cm", "height_m",
    "lean_deg", "forked", "visible_fraction", "bh_x_m", "bh_y_m", "bh_z_m", "latitude_deg", "longitude_deg"};
constexpr size_t kOldTreeColumns = 12;

void WriteRows(const std::string& path, const std::vector<sim::TreeTruth>& trees, bool saplings,
               const LocalTangentFrame& world) {
  io::CsvWriter csv(path, kTreeColumns);
  int64_t sapling_id = 0;
  for (const auto& t : trees) {
    if (t.sapling != saplings) continue;
    csv.Add(saplings ? --sapling_id : static_cast<int64_t>(t.tree_id))
        .Add(t.x_m, 4)
        .Add(t.y_m, 4)
        .Add(t.z_base_m, 4)
        .Add(t.dbh_cm, 3)
        .Add(t.height_m, 3)
        .Add(t.lean_deg, 3)
        .Add(static_cast<int64_t>(t.forked ? 1 : 0))
        .Add(t.visible_fraction, 3)
        .Add(t.breast_height_centre_m.x(), 4)
        .Add(t.breast_height_centre_m.y(), 4)
        .Add(t.breast_height_centre_m.z(), 4);
    const Geodetic g = world.GeodeticFromEnu(t.breast_height_centre_m);
    csv.Add(g.latitude_deg, 9).Add(g.longitude_deg, 9);
    csv.EndRow();
  }
  csv.Close();
}

}  // namespace

void WriteTruthTrees(const std::string& path, const std::vector<sim::TreeTruth>& trees,
                     const LocalTangentFrame& world) {
  WriteRows(path, trees, false, world);
}

void WriteTruthSaplings(const std::string& path, const std::vector<sim::TreeTruth>& trees,
                        const LocalTangentFrame& world) {
  WriteRows(path, trees, true, world);
}

std::vector<sim::TreeTruth> ReadTruthTrees(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": no such file");
  std::string line;
  std::getline(in, line);
  std::string expected, expected_old;
  for (size_t c = 0; c < kTreeColumns.size(); ++c) {
    expected += (c ? "," : "") + kTreeColumns[c];
    if (c < kOldTreeColumns) expected_old += (c ? "," : "") + kTreeColumns[c];
  }
  if (line != expected && line != expected_old) {
    throw Error(path + ": not a forestinv truth trees.csv (header '" + line + "')");
  }
  const size_t columns = line == expected ? kTreeColumns.size() : kOldTreeColumns;
  std::vector<sim::TreeTruth> trees;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::istringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(cell.empty() ? std::nan("") : std::stod(cell));
    if (v.size() != columns) {
      throw Error(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(columns) + " cells");
    }
    sim::TreeTruth t;
    t.tree_id = static_cast<int32_t>(v[0]);
    t.x_m = v[1];
    t.y_m = v[2];
    t.z_base_m = v[3];
    t.dbh_cm = v[4];
    t.height_m = v[5];
    t.lean_deg = v[6];
    t.forked = v[7] != 0;
    t.visible_fraction = v[8];
    t.sapling = t.tree_id < 0;
    t.breast_height_centre_m = Eigen::Vector3d(v[9], v[10], v[11]);
    trees.push_back(t);
  }
  return trees;
}

Raster SampleTruthDem(const sim::Terrain& terrain, double cell_size_m) {
  const int w = static_cast<int>(std::ceil(2 * terrain.HalfExtentX() / cell_size_m));
  const int h = static_cast<int>(std::ceil(2 * terrain.HalfExtentY() / cell_size_m));
  Raster dem(w, h, -terrain.HalfExtentX(), terrain.HalfExtentY(), cell_size_m, 0.0f);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      dem.At(r, c) = static_cast<float>(terrain.HeightAt(dem.CellCentreX(c), dem.CellCentreY(r)));
    }
  }
  return dem;
}

}  // namespace forestinv::pipeline
