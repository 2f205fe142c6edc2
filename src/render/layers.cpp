#include <stdexcept>
#include <string>

#include "render/renderer.h"

namespace bpm2d {
namespace {

constexpr std::array<std::string_view, 8> kNames{"clumps",       "forces",    "joints", "cracks",
                                                 "displacement", "fragments", "stress", "walls"};

std::string valid_names() {
  std::string s;
  for (std::string_view n : kNames) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

}  // namespace

const std::array<Layer, 8>& all_layers() {
  static const std::array<Layer, 8> layers{kLayerClumps,       kLayerForces,    kLayerJoints, kLayerCracks,
                                           kLayerDisplacement, kLayerFragments, kLayerStress, kLayerWalls};
  return layers;
}

Layer parse_layer(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (name == kNames[i]) return all_layers()[i];
  }
  throw std::invalid_argument("unknown render layer '" + std::string(name) +
                              "'; valid layers: " + valid_names());
}

unsigned parse_layers(std::string_view list) {
  auto trim = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  list = trim(list);
  if (list == "all") return kAllLayers;
  if (list == "none" || list.empty()) return 0;
  unsigned mask = 0;
  while (true) {
    const std::size_t comma = list.find(',');
    mask |= parse_layer(trim(list.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return mask;
}

std::string_view layer_name(Layer layer) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (all_layers()[i] == layer) return kNames[i];
  }
  throw std::invalid_argument("layer_name: not a single layer bit: " +
                              std::to_string(static_cast<unsigned>(layer)));
}

}  // namespace bpm2d
