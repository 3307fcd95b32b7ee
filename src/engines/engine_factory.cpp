#include "engines/engine_factory.h"

#include <algorithm>

#include "core/errors.h"
#include "core/json_reader.h"
#include "engines/box2d/box2d_engine.h"
#include "engines/dem/dem_engine.h"

namespace tiltbox {
namespace {

// Reads /engines/NAME from the scene document; an absent block means all defaults.
template <typename Settings>
Settings read_settings(const Scene& scene, const std::string& name) {
  static const nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json* block = &empty;
  if (scene.document && scene.document->contains("engines") && (*scene.document)["engines"].contains(name)) {
    block = &(*scene.document)["engines"][name];
  }
  JsonReader r(*block, scene.file, "/engines/" + name);
  return Settings::read(r);
}

}  // namespace

std::vector<std::string> engine_names() { return {"box2d", "dem"}; }

ContactModel contact_model(const Scene& scene) {
  ContactModel m;
  m.rod_length = scene.rod_length;
  m.density = scene.material.density;
  m.friction = scene.material.friction_coefficient();
  m.rolling_friction = scene.material.rolling_friction;
  m.kn = scene.material.kn;
  m.ks = scene.material.ks;
  m.eta_n = scene.material.eta_n;
  m.eta_s = scene.material.eta_s;
  m.restitution = scene.material.restitution;
  return m;
}

void validate_engine_settings(const Scene& scene) {
  if (!scene.document || !scene.document->contains("engines")) return;
  const auto names = engine_names();
  for (const auto& [key, _] : (*scene.document)["engines"].items()) {
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(scene.file, "/engines/" + key, "unknown engine (known: " + list + ")");
    }
  }
  read_settings<Box2DSettings>(scene, "box2d");
  read_settings<DemSettings>(scene, "dem");
}

std::unique_ptr<Engine> make_deposition_engine(const Scene& scene) {
  return std::make_unique<Box2DEngine>(contact_model(scene), Box2DSettings::for_deposition());
}

namespace {

std::unique_ptr<Engine> construct_engine(const std::string& name, const Scene& scene) {
  if (name == "box2d") {
    return std::make_unique<Box2DEngine>(contact_model(scene), read_settings<Box2DSettings>(scene, "box2d"));
  }
  if (name == "dem") {
    try {
      return std::make_unique<DemEngine>(contact_model(scene), read_settings<DemSettings>(scene, "dem"),
                                         0.5 * scene.smallest_diameter());
    } catch (const std::invalid_argument& e) {
      throw InputError(scene.file, "/engines/dem", e.what());
    }
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<Engine> make_engine(const std::string& name, const Scene& scene) {
  if (auto engine = construct_engine(name, scene)) {
    engine->expect_bond_to_weight(scene.bond_to_smallest_weight());  // for its caveats
    return engine;
  }
  std::string list;
  for (const auto& n : engine_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError(scene.file, "", "unknown engine \"" + name + "\" (known: " + list + ")");
}

}  // namespace tiltbox
