// Paths of the shared BVH clips and a cache of their retargeted versions (tests only).
#pragma once

#include "bvh.hpp"
#include "retarget.hpp"

#include <map>
#include <string>

namespace marionette::synthesizer::testing {

inline std::string bandai(const std::string& take) {
  return std::string(MARIONETTE_SHARED_DIR) + "/data/bvh/bandai-namco-cc-by-nc/dataset-1_" + take + ".bvh";
}
inline std::string cmu(const std::string& take) {
  return std::string(MARIONETTE_SHARED_DIR) + "/data/bvh/cmu/" + take + ".bvh";
}

// Retargeted clip by path, loaded once per test binary.
inline const avatar_clip& retargeted(const std::string& path) {
  static std::map<std::string, avatar_clip> cache;
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, retarget(load_bvh_file(path), path).clip).first;
  return it->second;
}

}  // namespace marionette::synthesizer::testing
