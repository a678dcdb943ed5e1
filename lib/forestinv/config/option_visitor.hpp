#pragma once
// Options structs describe their fields once, through a Visit() member:
//
//   template <class V> void Visit(V& v) {
//     v("cell_size_m", cell_size_m, "DEM raster cell size");
//   }
//
// and these helpers turn that description into JSON in/out with a strict key
// check (an unknown key is an error that names it, with the section prefix),
// and a key list with help text for --print-config and --help.
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "forestinv/core/error.hpp"

namespace forestinv::config {

namespace detail {

struct ToJsonVisitor {
  nlohmann::json* out;
  template <class T>
  void operator()(const char* key, const T& value, const char* /*help*/) {
    (*out)[key] = value;
  }
};

struct FromJsonVisitor {
  const nlohmann::json* in;
  std::string prefix;
  std::set<std::string>* seen;
  template <class T>
  void operator()(const char* key, T& value, const char* /*help*/) {
    auto it = in->find(key);
    if (it == in->end()) return;
    seen->insert(key);
    try {
      // Reject silent conversions nlohmann would make (e.g. 1.5 into an int).
      if constexpr (std::is_same_v<T, bool>) {
        if (!it->is_boolean()) throw Error("expected true or false");
      } else if constexpr (std::is_integral_v<T>) {
        if (!it->is_number_integer()) throw Error("expected an integer");
        if constexpr (std::is_unsigned_v<T>) {
          if (it->template get<long long>() < 0) throw Error("expected a non-negative integer");
        }
      } else if constexpr (std::is_floating_point_v<T>) {
        if (!it->is_number()) throw Error("expected a number");
      } else if constexpr (std::is_same_v<T, std::string>) {
        if (!it->is_string()) throw Error("expected a string");
      }
      value = it->template get<T>();
    } catch (const std::exception& e) {
      throw Error(prefix + key + ": " + e.what() + " (got " + it->dump() + ")");
    }
  }
};

struct HelpVisitor {
  std::string prefix;
  std::vector<std::pair<std::string, std::string>>* out;
  template <class T>
  void operator()(const char* key, const T& /*value*/, const char* help) {
    out->emplace_back(prefix + key, help);
  }
};

}  // namespace detail

template <class Options>
nlohmann::json ToJson(const Options& options) {
  nlohmann::json out = nlohmann::json::object();
  detail::ToJsonVisitor v{&out};
  const_cast<Options&>(options).Visit(v);
  return out;
}

// Reads `in` into `options` (missing keys keep their value); `section` is the
// prefix used in messages ("cluster."). Throws Error naming an unknown key or a
// value of the wrong type, then one that fails Check().
template <class Options>
void FromJson(const nlohmann::json& in, const std::string& section, Options* options) {
  if (!in.is_object()) throw Error(section + ": expected an object (got " + in.dump() + ")");
  std::set<std::string> seen;
  detail::FromJsonVisitor v{&in, section, &seen};
  options->Visit(v);
  for (auto it = in.begin(); it != in.end(); ++it) {
    if (seen.count(it.key()) == 0) throw Error(section + it.key() + ": unknown key");
  }
  std::string why;
  if (!options->Check(&why)) throw Error(section + why);
}

template <class Options>
std::vector<std::pair<std::string, std::string>> KeyHelp(const std::string& section) {
  std::vector<std::pair<std::string, std::string>> out;
  Options options;
  detail::HelpVisitor v{section, &out};
  options.Visit(v);
  return out;
}

}  // namespace forestinv::config
