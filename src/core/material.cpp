#include "core/material.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "core/json_reader.h"
#include "core/vec.h"

namespace tiltbox {

double Material::friction_coefficient() const { return std::tan(deg_to_rad(friction_deg)); }

nlohmann::json Material::to_json() const {
  return {{"name", name},   {"density", density}, {"friction_deg", friction_deg},
          {"kn", kn},       {"ks", ks},           {"eta_n", eta_n},
          {"eta_s", eta_s}, {"restitution", restitution}, {"rolling_friction", rolling_friction}};
}

Material read_material_object(JsonReader& r, const std::string& name) {
  Material m;
  m.name = name;
  r.allow("description");
  if (r.has("description")) r.at("description").as_string();
  m.density = r.number("density", Range::open_closed(0.0, 1e5));
  m.friction_deg = r.number("friction_deg", {0.0, 90.0, false, true});
  m.kn = r.number("kn", Range::positive());
  m.ks = r.number("ks", Range::non_negative());
  m.eta_n = r.number("eta_n", Range::non_negative());
  m.eta_s = r.number("eta_s", Range::non_negative());
  m.restitution = r.number_or("restitution", 0.0, Range::closed(0.0, 1.0));
  m.rolling_friction = r.number_or("rolling_friction", 0.0, Range::closed(0.0, 1.0));
  r.finish();
  return m;
}

Material read_material(JsonReader value, const std::string& scene_dir) {
  if (value.is_object()) return read_material_object(value, "inline");
  const std::string preset = value.as_string();
  // A preset is a file name under materials/: letters, digits, '-', '_', '.', no path,
  // at most 64 characters (a longer one makes the file system refuse the lookup itself).
  const bool name_ok = !preset.empty() && preset.size() <= 64 && preset.find("..") == std::string::npos &&
                       std::all_of(preset.begin(), preset.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
                       });
  if (!name_ok) {
    value.fail("must be a preset name such as \"rods-paper\" (letters, digits, '-', '_', at most 64) or a "
               "material object (got \"" + preset.substr(0, 80) + (preset.size() > 80 ? "..." : "") + "\")");
  }
  namespace fs = std::filesystem;
  const fs::path candidates[] = {fs::path(scene_dir) / "materials" / (preset + ".json"),
                                 fs::path(TILTBOX_MATERIALS_DIR) / (preset + ".json")};
  for (const auto& candidate : candidates) {
    std::error_code missing;
    if (!fs::exists(candidate, missing)) continue;
    const nlohmann::json doc = JsonReader::parse_file(candidate.string());
    JsonReader root(doc, candidate.string(), "");
    return read_material_object(root, preset);
  }
  value.fail("unknown material preset \"" + preset + "\" (looked in " + candidates[0].parent_path().string() +
             " and " + candidates[1].parent_path().string() + ")");
}

}  // namespace tiltbox
