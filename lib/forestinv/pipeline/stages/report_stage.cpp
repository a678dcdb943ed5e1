#include "forestinv/pipeline/stages/report_stage.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/crs.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/las_classes.hpp"
#include "forestinv/io/png.hpp"
#include "forestinv/pipeline/manifest.hpp"
#include "forestinv/pipeline/stages/fit_dbh_stage.hpp"
#include "forestinv/pipeline/stages/georeference_file.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"
#include "forestinv/pipeline/work_dir.hpp"
#include "forestinv/report/report_products.hpp"
#include "forestinv/trees/tree_height.hpp"

namespace forestinv::pipeline {
namespace {

constexpr const char* kFits = "fit-dbh/stems.json";
constexpr const char* kDem = "normalize-dem/dem.tif";
constexpr const char* kMap = "cluster/map.pcd";
constexpr const char* kGeoreference = "odometry/georeference.json";

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

report::TreeRow RowFromFit(const trees::StemFit& f) {
  report::TreeRow row;
  row.tree_id = f.tree_id;
  row.x_m = f.breast_height_centre_m.x();
  row.y_m = f.breast_height_centre_m.y();
  row.z_base_m = f.base_m.z();
  row.dbh_cm = 100.0 * f.dbh_m;
  row.height_m = f.height_m;
  row.basal_area_m2 = report::BasalAreaM2(row.dbh_cm);
  row.fit_rmse_cm = 100.0 * f.rmse_m;
  row.arc_coverage_deg = f.arc_coverage_deg;
  row.n_points = f.num_points;
  row.quality = f.quality;
  row.quality_reason = f.reason;
  return row;
}

// A copy of `j` with every floating-point number at 4 significant digits: the
// manifest keeps full precision, a person reads 0.7662, not 0.7661931952932117.
nlohmann::json ForReading(const nlohmann::json& j) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v)) return j;
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.4g", v);
    return std::strtod(buf, nullptr);
  }
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = ForReading(it.value());
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : j) out.push_back(ForReading(e));
    return out;
  }
  return j;
}

// The run so far, for report.html: stage timings, each stage's figures, the settings.
nlohmann::ordered_json RunInfo(const StageContext& context) {
  nlohmann::ordered_json info = nlohmann::ordered_json::object();
  const Manifest manifest = Manifest::Load(WorkDir(context.work_dir).ManifestPath());
  nlohmann::ordered_json timings = nlohmann::ordered_json::object();
  nlohmann::ordered_json figures = nlohmann::ordered_json::object();
  for (const char* stage : {"odometry", "segment", "normalize-dem", "cluster", "fit-dbh"}) {
    const auto it = manifest.stages.find(stage);
    if (it == manifest.stages.end() || it->second.status != "ok") continue;
    timings[stage] = std::round(it->second.duration_s * 100.0) / 100.0;
    figures[stage] = ForReading(it->second.metrics);
  }
  info["Input"] = {{"log", context.log_path}, {"kind", InputKindName(context.input_kind)}};
  info["Timings (s)"] = timings;
  info["Stage figures"] = figures;
  info["Settings"] = context.config->ToJson();
  return info;
}

// The final map for GIS and point-cloud viewers: LAS classification codes
// from the labels (io/las_classes.hpp), height_m and tree_id as extra bytes.
PointCloud MapForLas(const PointCloud& map) {
  PointCloud out = map;
  const auto& label = map.Field(kLabelField);
  const auto& height = map.Field(kHeightField);
  std::vector<double>& cls = out.AddField("classification", FieldType::kUInt8);
  for (size_t i = 0; i < map.size(); ++i) {
    cls[i] = io::LasClassFromSemantic(static_cast<SemanticClass>(static_cast<int>(label[i])), height[i]);
  }
  out.RemoveField(kLabelField);
  return out;
}

// One LAS per tree: its stem points and the crown points nearest its axis.
size_t WriteTreeClouds(const std::string& folder, const PointCloud& map, const std::vector<trees::StemFit>& fits,
                       const config::Config& config, const std::string& crs_wkt) {
  std::filesystem::create_directories(folder);
  const auto& tree_id = map.Field(kTreeIdField);
  const auto& label = map.Field(kLabelField);
  std::map<int32_t, size_t> index_of;
  std::vector<trees::StemPoints> stems(fits.size());
  for (size_t k = 0; k < fits.size(); ++k) {
    index_of[fits[k].tree_id] = k;
    stems[k].tree_id = fits[k].tree_id;
  }
  std::vector<uint32_t> crown;
  for (size_t i = 0; i < map.size(); ++i) {
    const auto id = static_cast<int32_t>(tree_id[i]);
    if (auto it = index_of.find(id); id > 0 && it != index_of.end()) {
      stems[it->second].point_indices.push_back(static_cast<uint32_t>(i));
    } else if (id <= 0 && (label[i] == static_cast<double>(SemanticClass::kFoliage) ||
                           label[i] == static_cast<double>(SemanticClass::kTrunk))) {
      crown.push_back(static_cast<uint32_t>(i));
    }
  }
  const auto axes = trees::StemAxisPositions(map, stems, fits);
  const auto owner = trees::AssignCrownPoints(map, crown, axes, config.fit_dbh.crown_radius_m);
  for (size_t c = 0; c < crown.size(); ++c) {
    if (owner[c] >= 0) stems[owner[c]].point_indices.push_back(crown[c]);
  }
  const PointCloud las_map = MapForLas(map);
  for (const auto& stem : stems) {
    PointCloud tree;
    tree.Reserve(stem.point_indices.size());
    for (const auto& f : las_map.fields()) tree.AddField(f.name, f.type);
    for (uint32_t i : stem.point_indices) tree.PushBackFrom(las_map, i);
    char name[32];
    std::snprintf(name, sizeof(name), "tree_%04d.las", stem.tree_id);
    io::WriteLas((std::filesystem::path(folder) / name).string(), tree, crs_wkt);
  }
  return stems.size();
}

class ReportStage : public Stage {
 public:
  std::string_view Name() const override { return "report"; }
  std::string_view Description() const override {
    return "Write trees.csv, plot summary, GeoJSON, the classified LAS map and a self-contained report.html";
  }
  std::vector<std::string> Inputs(InputKind kind) const override {
    if (kind == InputKind::kSurveyLog) return {kFits, kDem, kMap, kGeoreference};
    return {kFits, kDem, kMap};
  }
  std::vector<std::string> Outputs() const override {
    return {"report/trees.csv",       "report/trees.geojson",  "report/plot_summary.csv",
            "report/dbh_classes.csv", "report/summary.json",   "report/stem_map.png",
            "report/dbh_histogram.png", "report/height_dbh.png", "report/report.html",
            "report/map.las"};
  }
  nlohmann::json Params(const config::Config& config) const override {
    return {{"report", config.ToJson()["report"]}};
  }
  int Version() const override { return 3; }  // 3: latitude and longitude from the georeference

  StageResult Run(const StageContext& context) const override {
    const config::ReportOptions& options = context.config->report;
    const std::string fits_path = context.InputPath(kFits);
    std::vector<trees::StemFit> fits;
    try {
      fits = StemFitsFromJson(nlohmann::json::parse(ReadText(fits_path)), fits_path);
    } catch (const nlohmann::json::exception& e) {
      throw Error(fits_path + ": not valid JSON (" + e.what() + ")");
    }
    report::ReportInputs inputs;
    for (const auto& f : fits) inputs.trees.push_back(RowFromFit(f));
    const std::string georeference_path =
        context.input_kind == InputKind::kSurveyLog ? context.InputPath(kGeoreference) : std::string();
    if (!georeference_path.empty()) {
      const MapGeoreference g = ReadGeoreferenceFile(georeference_path);
      for (auto& row : inputs.trees) {
        if (!g.georeferenced || !std::isfinite(row.x_m) || !std::isfinite(row.y_m)) continue;
        const double z = std::isfinite(row.z_base_m) ? row.z_base_m : 0.0;
        const Geodetic place = g.GeodeticOf(Eigen::Vector3d(row.x_m, row.y_m, z));
        row.latitude_deg = place.latitude_deg;
        row.longitude_deg = place.longitude_deg;
      }
    }
    // The map's coordinate system travels in the DEM (normalize-dem writes it there).
    std::string crs;
    inputs.dem = io::ReadGeoTiff(context.InputPath(kDem), &crs);
    config::ReportOptions report_options = options;
    const int epsg = io::EpsgOfCrsWkt(crs);
    if (report_options.crs_name.empty() && epsg > 0) {
      report_options.crs_name = "urn:ogc:def:crs:EPSG::" + std::to_string(epsg);
    }
    inputs.hillshade = dem::Hillshade(inputs.dem, context.config->dem.hillshade_azimuth_deg,
                                      context.config->dem.hillshade_altitude_deg);
    inputs.subtitle = context.log_path + " · " + NowIso8601();
    inputs.run_info = RunInfo(context);
    const report::ReportProducts products = report::BuildReport(inputs, report_options);

    WriteFileAtomic(context.OutputPath("trees.csv"), products.trees_csv);
    WriteFileAtomic(context.OutputPath("trees.geojson"), products.trees_geojson);
    WriteFileAtomic(context.OutputPath("plot_summary.csv"), products.plot_summary_csv);
    WriteFileAtomic(context.OutputPath("dbh_classes.csv"), products.dbh_classes_csv);
    WriteFileAtomic(context.OutputPath("summary.json"), products.summary_json.dump(2) + "\n");
    WriteBytes(context.OutputPath("stem_map.png"), products.stem_map_png);
    WriteBytes(context.OutputPath("dbh_histogram.png"), products.dbh_histogram_png);
    WriteBytes(context.OutputPath("height_dbh.png"), products.height_dbh_png);
    WriteFileAtomic(context.OutputPath("report.html"), products.report_html);

    const PointCloud map = ReadStageMap(context.InputPath(kMap), kTreeIdField);
    io::WriteLas(context.OutputPath("map.las"), MapForLas(map), crs);
    StageResult result;
    if (options.write_tree_clouds) {
      result.metrics["tree_clouds"] = WriteTreeClouds(context.OutputPath("trees"), map, fits, *context.config, crs);
    }
    const report::PlotStats& s = products.stats;
    result.metrics["trees"] = s.n_trees;
    result.metrics["area_m2"] = s.area.area_m2;
    result.metrics["stems_per_ha"] = s.stems_per_ha;
    result.metrics["basal_area_m2_per_ha"] = s.basal_area_m2_per_ha;
    result.metrics["qmd_cm"] = s.qmd_cm;
    result.metrics["lorey_height_m"] = s.lorey_height_m;
    if (fits.empty()) result.warnings.push_back("no trees: the tables are empty");
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeReportStage() { return std::make_unique<ReportStage>(); }

}  // namespace forestinv::pipeline
