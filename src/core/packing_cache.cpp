#include "core/packing_cache.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/hash.h"
#include "core/outputs.h"

namespace tiltbox {
namespace {

constexpr const char* kKeyPrefix = "# tiltbox-packing key=";
constexpr const char* kReportPrefix = "# report=";

}  // namespace

std::string default_cache_dir() {
  if (const char* d = std::getenv("TILTBOX_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/tiltbox";
  if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/tiltbox";
  return ".tiltbox-cache";
}

std::string cache_file_for(const std::string& cache_dir, const nlohmann::json& key) {
  return (std::filesystem::path(cache_dir) / ("packing-" + fnv1a_hex(key.dump()) + ".csv")).string();
}

std::optional<Packing> load_cached_packing(const std::string& file, const nlohmann::json& key,
                                           PackingReport& report) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  std::string line;
  if (!std::getline(in, line) || line != kKeyPrefix + key.dump()) return std::nullopt;  // other spec or version
  if (!std::getline(in, line) || line.rfind(kReportPrefix, 0) != 0) return std::nullopt;
  try {
    const auto saved = nlohmann::json::parse(line.substr(std::string(kReportPrefix).size()));
    report.target_void_ratio = saved.at("target_void_ratio").get<double>();
    report.void_ratio = saved.at("void_ratio").get<double>();
    report.deposited = saved.at("deposited").get<std::size_t>();
    report.carved = saved.at("carved").get<std::size_t>();
    report.lost_in_slump = saved.at("lost_in_slump").get<std::size_t>();
    report.generation_wall_time_s = saved.at("generation_wall_time_s").get<double>();
    report.generation_sim_time_s = saved.at("generation_sim_time_s").get<double>();
    for (auto [stage, name] : {std::pair{&report.deposition, "deposition"}, std::pair{&report.slump, "slump"}}) {
      const auto& j = saved.at(name);
      *stage = {j.at("at_rest").get<bool>(), j.at("sim_time_s").get<double>(),
                j.at("p99_speed_m_per_s").get<double>(), j.at("max_speed_m_per_s").get<double>()};
    }
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
  Packing p;
  while (std::getline(in, line)) {
    double x, y, r;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &x, &y, &r) != 3) return std::nullopt;  // damaged: regenerate
    p.centre.emplace_back(x, y);
    p.radius.push_back(r);
  }
  if (p.size() == 0) return std::nullopt;
  report.from_cache = true;
  report.source = file;
  return p;
}

void store_cached_packing(const std::string& file, const nlohmann::json& key, const Packing& packing,
                          const PackingReport& report) {
  std::ostringstream out;
  nlohmann::json saved = report.to_json();
  for (const char* derived : {"from_cache", "source", "count_per_size", "mass_fraction_per_size", "void_ratio_on_target",
                              "deposition_friction"}) {
    saved.erase(derived);
  }
  out << kKeyPrefix << key.dump() << '\n' << kReportPrefix << saved.dump() << '\n';
  for (std::size_t i = 0; i < packing.size(); ++i) {
    out << exact(packing.centre[i].x()) << ',' << exact(packing.centre[i].y()) << ',' << exact(packing.radius[i])
        << '\n';
  }
  write_file_atomically(file, out.str());
}

Packing prepare_packing(const Scene& scene, const EngineMaker& make_deposition_engine, const std::string& cache_dir,
                        PackingReport& report, const StatusSink& status) {
  if (scene.packing.region == PackingSpec::Region::File) {
    Packing p = read_packing_file(scene.packing.file, scene);
    report = PackingReport{};
    report.target_void_ratio = scene.packing.target_void_ratio;
    report.count_per_size = count_per_size(p, scene.packing.sizes);
    report.mass_fraction_per_size = mass_fraction_per_size(p, scene.packing.sizes);
    report.source = scene.packing.file;
    return p;
  }
  const auto probe = make_deposition_engine();
  const nlohmann::json key = packing_key(scene, *probe);
  const std::string file = cache_dir.empty() ? std::string() : cache_file_for(cache_dir, key);
  if (!file.empty()) {
    if (auto cached = load_cached_packing(file, key, report)) {
      // Derived from the rows, not stored: they cannot disagree with the discs.
      report.count_per_size = count_per_size(*cached, scene.packing.sizes);
      report.mass_fraction_per_size = mass_fraction_per_size(*cached, scene.packing.sizes);
      report.deposition_friction = scene.packing.deposition_friction;  // it is in the key
      if (status) status("packing: from cache " + file);
      return *cached;
    }
  }
  Packing p = generate_wedge_packing(scene, make_deposition_engine, report, status);
  if (!file.empty()) {
    store_cached_packing(file, key, p, report);
    report.source = file;
  }
  return p;
}

}  // namespace tiltbox
