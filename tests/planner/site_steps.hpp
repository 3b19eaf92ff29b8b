#pragma once
// The largest distance any site of the figure moves between two consecutive frames of a
// trajectory (forward kinematics of the written frames), for the collision filter's speed limit
// (AvoidanceOptions::max_site_speed).
#include <cstddef>
#include <functional>
#include <string>

#include "posture/kinematics.hpp"
#include "posture/trajectory.hpp"

namespace posture::test {

struct SiteStep {
  double distance = 0.0;  // m
  std::size_t frame = 0;  // between frame - 1 and frame
  std::string site;
};

/// Over the frames `counted` accepts (by index; all when empty).
inline SiteStep largest_site_step(const Figure& f, const Trajectory& t,
                                  const std::function<bool(std::size_t)>& counted = {}) {
  SiteStep worst;
  if (t.frames.empty()) return worst;
  KinematicsData a(f), b(f);
  forward_kinematics(f, a, t.frames.front().q);
  for (std::size_t i = 1; i < t.frames.size(); ++i) {
    forward_kinematics(f, b, t.frames[i].q);
    if (!counted || counted(i))
      for (int s = 0; s < static_cast<int>(f.sites.size()); ++s) {
        const double d = (site_position(f, b, s) - site_position(f, a, s)).norm();
        if (d > worst.distance) worst = {d, i, f.sites[static_cast<std::size_t>(s)].name};
      }
    std::swap(a, b);
  }
  return worst;
}

}  // namespace posture::test
