#include "forestinv/pipeline/stages/georeference_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/core/xyz_qxyzw.hpp"

namespace forestinv::pipeline {

Geodetic MapGeoreference::GeodeticOf(const Eigen::Vector3d& map_point_m) const {
  return LocalTangentFrame(origin).GeodeticFromEnu(enu_from_map * map_point_m);
}

MapGeoreference ReadGeoreferenceFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  MapGeoreference g;
  try {
    nlohmann::json j;
    in >> j;
    g.georeferenced = j.at("georeferenced").get<bool>();
    g.fixes = j.value("fixes", uint64_t{0});
    if (!g.georeferenced) {
      g.reason = j.value("reason", std::string());
      return g;
    }
    const auto& o = j.at("origin");
    g.origin = {o.at("latitude_deg").get<double>(), o.at("longitude_deg").get<double>(),
                o.at("ellipsoidal_height_m").get<double>()};
    const auto v = j.at("enu_from_map_xyz_qxyzw").get<std::vector<double>>();
    if (v.size() != 7) throw Error(path + ": enu_from_map_xyz_qxyzw must hold 7 numbers");
    g.enu_from_map = IsometryFromXyzQxyzw({v[0], v[1], v[2], v[3], v[4], v[5], v[6]});
    g.observations = j.at("fit").at("observations").get<uint64_t>();
    g.residual_rms_horizontal_m = j.at("fit").at("residual_rms_horizontal_m").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not a forestinv georeference (" + e.what() + ")");
  }
  return g;
}

}  // namespace forestinv::pipeline
