// Style synthesis in the ICA domain (paper 5.3, eq 23):
//   m'(t) = E{m} + (PA)_1 (c(t) - c_1(t)) + alpha (PA)_1 c_1(t) + (1 - alpha) (PA)_2 c_2(t)
// m(t) is the candidate joints' rotation curves of the example clip (rotation vectors, degrees:
// smooth and free of the gimbal lock that Euler angles of retargeted bones run into), c_1 the
// selected clip components with mixing columns (PA)_1, c_2 the style's components (another clip
// or the hand gesture's orientation curves), time-aligned to the clip and carried into joint
// space through (PA)_1 with the sign that correlates best with c_1, so that both sides of the
// blend have the clip's spatial pattern and the style's time course and character.
//
// Steps, one function each: decompose (FastICA of the joint curves), align (stretch the style
// components over the clip's duration, playback speed optionally), edit (blend / add / tune /
// transfer), post-process (DOF, joint limits, foot contacts), reconstruct (add back what PCA
// removed). Thread-safe: functions of their arguments only.
#pragma once

#include "avatar_clip.hpp"
#include "fastica.hpp"
#include "joint_limits.hpp"
#include "motion_metrics.hpp"

#include <string>
#include <vector>

namespace marionette::synthesizer {

enum class edit_operation { blend, add, tune, transfer };
const char* operation_name(edit_operation op);
bool parse_operation(const std::string& text, edit_operation& op);

struct synthesis_settings {
  edit_operation operation = edit_operation::blend;
  double alpha = 0.5;  // eq 23 blending weight (1 = the clip unchanged)
  int components = 1;  // how many leading components are exchanged (c_1 and c_2)
  double gain = 1.0;   // gain on the style component (amplitude modulation)
  fastica_settings ica{.max_reconstruction_error = 1.0};  // PCA keeps components to within 1 degree
  bool apply_dof = true;                                  // locked DOF keep the source's value
  bool apply_limits = true;                               // soft joint limits
  bool keep_contacts = true;  // legs and hips follow the source while a foot is in contact
  contact_settings contacts{};
  double contact_ramp_s = 0.4;  // fade in and out of the contact correction, seconds
};

// Rotation-vector curves (degrees) of the given bones: 3 rows per bone, one column per frame.
Eigen::MatrixXd joint_curves(const avatar_clip& clip, const std::vector<int>& bones);
// Writes curves back into clip (the inverse of joint_curves).
void set_joint_curves(avatar_clip& clip, const std::vector<int>& bones, const Eigen::MatrixXd& curves);

// Resamples each row (a component over time) to `frames` samples spanning the same duration,
// with Catmull-Rom interpolation; `speed` > 1 plays the curve faster (it then ends early and holds).
Eigen::MatrixXd align_in_time(const Eigen::MatrixXd& curves, int frames, double speed = 1.0);

struct synthesis_result {
  avatar_clip motion;
  fastica_model clip_model;
  fastica_model style_model;
  int limit_violations_before = 0;  // samples outside the hard limits before post-processing
  int limit_violations = 0;         // after post-processing
  double fit_ms = 0.0;              // both FastICA fits
};

// The whole synthesis. style_curves: n_s x T_s curves (any units); limits: from the database
// (include_clip(limits, clip) is applied inside). Throws std::invalid_argument on empty input.
synthesis_result synthesize(const avatar_clip& clip, const std::vector<int>& bones,
                            const Eigen::MatrixXd& style_curves, const joint_limits& limits,
                            const synthesis_settings& settings, double speed = 1.0);

// Counts samples of clip outside the hard limits, on the given bones.
int count_limit_violations(const avatar_clip& clip, const std::vector<int>& bones,
                           const joint_limits& limits);

// Contact correction weights per frame (0..1) for one side, from the source's contacts.
std::vector<double> contact_weights(const std::vector<bool>& contact, double frame_time, double ramp_s);

}  // namespace marionette::synthesizer
