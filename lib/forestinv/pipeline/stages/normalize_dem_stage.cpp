#include "forestinv/pipeline/stages/normalize_dem_stage.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/dem/dem_builder.hpp"
#include "forestinv/dem/height_normalize.hpp"
#include "forestinv/dem/hillshade.hpp"
#include "forestinv/io/crs.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/png.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"

namespace forestinv::pipeline {
namespace {

constexpr const char* kInput = "segment/map.pcd";

class NormalizeDemStage : public Stage {
 public:
  std::string_view Name() const override { return "normalize-dem"; }
  std::string_view Description() const override {
    return "Build the ground model (TIN-interpolated DEM GeoTIFF, hillshade) and every point's height above it";
  }
  std::vector<std::string> Inputs(InputKind /*kind*/) const override { return {kInput}; }
  std::vector<std::string> Outputs() const override {
    return {"normalize-dem/dem.tif", "normalize-dem/hillshade.png", "normalize-dem/map.pcd"};
  }
  nlohmann::json Params(const config::Config& config) const override {
    return {{"dem", config.ToJson()["dem"]}};
  }
  int Version() const override { return 2; }

  StageResult Run(const StageContext& context) const override {
    const config::DemOptions& options = context.config->dem;
    const std::string input = context.InputPath(kInput);
    PointCloud map = ReadStageMap(input, kLabelField);
    if (map.empty()) throw Error(input + ": the map has no points");
    const std::vector<Eigen::Vector3d> ground = dem::GroundPoints(map, kLabelField);
    if (ground.empty()) {
      throw Error(input + ": no ground points, so no DEM: the map needs points labelled ground "
                          "(check the segment stage's output and segment.* options)");
    }
    const dem::DemResult built = dem::BuildDem(ground, dem::CloudExtent(map), options);
    if (built.ground_points_used < 3) {
      throw Error(input + ": only " + std::to_string(built.ground_points_used) +
                  " usable ground points: too few for a terrain model");
    }
    size_t extended_cells = 0;
    const Raster height_dem = dem::ExtendIntoNodata(built.dem, options.height_fill_m, &extended_cells);
    const std::vector<double> height = dem::HeightAboveGround(map, height_dem);
    std::vector<double>& field = map.AddField(kHeightField, FieldType::kFloat32);
    size_t without_height = 0;
    for (size_t i = 0; i < map.size(); ++i) {
      field[i] = height[i];
      if (!std::isfinite(height[i])) ++without_height;
    }

    const std::string crs = InputCrsWkt(context);
    io::WriteGeoTiff(context.OutputPath("dem.tif"), built.dem, crs);
    const dem::HillshadeImage shade =
        dem::Hillshade(built.dem, options.hillshade_azimuth_deg, options.hillshade_altitude_deg);
    io::WritePng(context.OutputPath("hillshade.png"), shade.width, shade.height, 1, shade.values);
    WriteStageMap(context.OutputPath("map.pcd"), map);

    StageResult result;
    const size_t cells = static_cast<size_t>(built.dem.width) * built.dem.height;
    result.metrics = {{"points", map.size()},
                      {"crs_epsg", io::EpsgOfCrsWkt(crs)},
                      {"georeferenced", !crs.empty()},
                      {"ground_points", built.ground_points_in},
                      {"ground_points_used", built.ground_points_used},
                      {"rejected_above_neighbours", built.rejected_above_neighbours},
                      {"rejected_below_neighbours", built.rejected_below_neighbours},
                      {"dem_width", built.dem.width},
                      {"dem_height", built.dem.height},
                      {"cell_size_m", built.dem.cell_size_m},
                      {"tin_cells", built.tin_cells},
                      {"filled_cells", built.filled_cells},
                      {"nodata_cells", built.nodata_cells},
                      {"max_gap_m", built.max_gap_m},
                      {"cells_extended_for_heights", extended_cells},
                      {"points_without_height", without_height}};
    if (cells > 0 && built.nodata_cells * 2 > cells) {
      result.warnings.push_back(std::to_string(built.nodata_cells) + " of " + std::to_string(cells) +
                                " DEM cells have no ground nearby (nodata): heights there are unknown");
    }
    if (without_height > 0) {
      result.warnings.push_back(std::to_string(without_height) +
                                " points lie over nodata DEM cells and have no height (NaN)");
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeNormalizeDemStage() { return std::make_unique<NormalizeDemStage>(); }

}  // namespace forestinv::pipeline
