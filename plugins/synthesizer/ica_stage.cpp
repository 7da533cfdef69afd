#include "ica_stage.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <filesystem>

namespace marionette::synthesizer {

namespace {

using sdk::http_error;
using sdk::http_request;
using sdk::http_response;

// Earth frame ENU (x east, y north, z up) to the avatar frame (x = -east, y = up, z = north).
quat earth_to_avatar(const quat& q_earth) {
  Eigen::Matrix3d c;
  c << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  return quat(c * q_earth.toRotationMatrix() * c.transpose());
}

std::string query_value(std::string_view target, std::string_view key) {
  const size_t q = target.find('?');
  if (q == std::string_view::npos) return {};
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) {
      std::string out;
      const std::string_view v = eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
      for (size_t i = 0; i < v.size(); ++i) {
        if (v[i] == '%' && i + 2 < v.size() && std::isxdigit(static_cast<unsigned char>(v[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(v[i + 2]))) {
          out += static_cast<char>(std::stoi(std::string(v.substr(i + 1, 2)), nullptr, 16));
          i += 2;
        } else {
          out += v[i] == '+' ? ' ' : v[i];
        }
      }
      return out;
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return {};
}

double clamp_or(double v, double lo, double hi, double fallback) {
  return std::isfinite(v) ? std::clamp(v, lo, hi) : fallback;
}

}  // namespace

ica_stage::ica_stage(sdk::host_ref host, const nlohmann::json& params)
    : stage(host),
      database_(host.data_dir().empty() ? "" : (std::filesystem::path(host.data_dir()) / "clips").string()),
      mappings_(
          host.data_dir().empty() ? "" : (std::filesystem::path(host.data_dir()) / "mappings.json").string()),
      tick_interval_(params.value("tick_interval", 1.0 / 60.0)),
      idle_after_(params.value("idle_after", 0.1)),
      history_s_(params.value("history", 10.0)),
      idle_clip_(params.value("idle_clip", std::string())),
      puppet_reference_(params.value("reset_blend", 0.3)) {
  player_.set_settings({params.value("return_time", 0.5), params.value("blend_in_time", 0.15)});
  // Edits are durable before their replies go out, written off the pipeline thread.
  database_.use_writer(writer());
  mappings_.use_writer(writer());
  host.declare("synthesized");
  host.declare("unmapped_gestures");
  host.declare("plain_playback", {"no_gesture_components"});
  host.declare("resets", {"heading", "full"});
  if (const std::string clips = params.value("clips_dir", std::string()); !clips.empty())
    for (const std::string& p : database_.load_folder(clips, "folder"))
      this->host().warn("clip skipped: " + p);
  for (const std::string& p : database_.load_uploads()) this->host().warn("uploaded clip skipped: " + p);
  if (!idle_clip_.empty()) {
    const clip_entry* idle = database_.find(idle_clip_);
    if (!idle) throw sdk::bad_params("idle_clip: no clip named '" + idle_clip_ + "'");
    player_.set_idle(std::make_shared<avatar_clip>(idle->clip));
  }
  for (const std::string& p : mappings_.load(database_)) this->host().warn("mapping skipped: " + p);
  if (const std::string seed = params.value("initial_mappings", std::string()); !seed.empty()) {
    try {
      mappings_.seed(seed, database_);
    } catch (const std::invalid_argument& e) {
      throw sdk::bad_params(std::string("initial_mappings: ") + e.what());
    }
  }
  add_routes();
}

const void* ica_stage::extension(std::string_view id) const {
  static const mar_skeleton_extension skeleton{[](const mar_stage*) { return &avatar_mar_skeleton(); }};
  return id == MARIONETTE_EXT_SKELETON ? &skeleton : nullptr;
}

mar_status ica_stage::process(const mar_message& m) {
  if (m.type == MAR_MSG_MOTION) {
    on_motion(*m.as.motion);
    return MAR_OK;
  }
  if (m.type == MAR_MSG_GESTURE) {
    on_gesture(*m.as.gesture);
    return MAR_OK;
  }
  return MAR_UNSUPPORTED;
}

void ica_stage::on_motion(const mar_motion_sample& s) {
  const quat q(s.q[0], s.q[1], s.q[2], s.q[3]);
  history_.push_back({s.t, q.normalized(), vec3(s.euler[0], s.euler[1], s.euler[2])});
  while (!history_.empty() && history_.front().t < s.t - history_s_) history_.pop_front();
  // The sensor's second button is a heading reset, a third a full one, as the viewer's buttons and
  // POST /api/pose/reset.
  if (s.imu.pressed & 2u) reset_pose(reset_mode::heading, "button");
  if (s.imu.pressed & 4u) reset_pose(reset_mode::full, "button");
  // Live puppetry: each puppetry mapping turns the first bone of its joints by the hand's
  // rotation since the reference (the first motion sample, or the last reset), in the avatar
  // frame, scaled by alpha.
  std::vector<std::pair<int, quat>> puppet;
  const quat relative = earth_to_avatar(puppet_reference_.relative(q, s.t));
  for (const auto& [id, mp] : mappings_.all())
    if (mp.mode == "puppetry" && !mp.bones.empty())
      puppet.emplace_back(mp.bones.front(), quat::Identity().slerp(mp.alpha, relative));
  player_.set_puppet(puppet);
  last_motion_host_ = host().now();
  last_motion_t_ = s.t;
  emit_pose(s.t);
}

Eigen::MatrixXd ica_stage::gesture_curves(double start_t, double end_t) const {
  std::vector<vec3> rows;
  for (const hand_sample& h : history_)
    if (h.t >= start_t && h.t <= end_t) rows.push_back(h.euler * deg_per_rad);
  Eigen::MatrixXd c(3, Eigen::Index(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    c.col(Eigen::Index(i)) = rows[i];
    if (i > 0)  // unwrap the Euler curves
      for (int k = 0; k < 3; ++k)
        c(k, Eigen::Index(i)) +=
            360.0 * std::round((c(k, Eigen::Index(i) - 1) - c(k, Eigen::Index(i))) / 360.0);
  }
  return c;
}

void ica_stage::on_gesture(const mar_gesture_event& e) {
  if (e.kind == MAR_GESTURE_REJECTED) {
    if (player_.playing() && player_.tag().rfind("preview:", 0) == 0) player_.stop(e.t);
    return;
  }
  if ((e.kind != MAR_GESTURE_RECOGNIZED && e.kind != MAR_GESTURE_PARTIAL) || e.name == nullptr) return;
  const mapping* mp = mappings_.for_gesture(e.name);
  if (!mp) {
    host().count("unmapped_gestures");
    // A preview started by partials that led with a mapped class: the gesture turned out to be
    // another one, so its motion must not play on.
    if (e.kind == MAR_GESTURE_RECOGNIZED && player_.playing() && player_.tag().rfind("preview:", 0) == 0)
      player_.stop(e.t);
    return;
  }
  const clip_entry* clip = database_.find(mp->clip);
  if (!clip) return;
  double rate = 1.0;
  if (mp->speed) rate *= clamp_or(e.speed, 0.25, 4.0, 1.0);
  if (mp->duration && std::isfinite(e.duration) && e.duration > 0.05)
    rate *= std::clamp(clip->clip.duration() / e.duration, 0.25, 4.0);
  // The gesture's orientation offset turns one bone of the motion this gesture plays, and only
  // that motion's: a partial that starts or modulates nothing must not turn the clip playing.
  const auto set_orientation = [&] {
    if (mp->orientation.empty()) return player_.set_offset(-1, quat::Identity());
    const double g = mp->orientation_gain;
    const vec3 o(clamp_or(e.orientation[0], -3.2, 3.2, 0.0), clamp_or(e.orientation[1], -3.2, 3.2, 0.0),
                 clamp_or(e.orientation[2], -3.2, 3.2, 0.0));
    // roll about the avatar's forward axis, pitch about its left axis, yaw about up
    player_.set_offset(*bone_by_name(mp->orientation),
                       axis_rotation(1, g * o[2]) * axis_rotation(0, g * o[1]) * axis_rotation(2, g * o[0]));
  };
  if (e.kind == MAR_GESTURE_PARTIAL) {
    // Live modulation of the preview this gesture started. A clip playing for a gesture already
    // recognized belongs to an earlier segment: the next gesture's partials leave it alone.
    // A preview starts only once the prefix is as near its class as a whole gesture must be:
    // the leading class of a prefix far over its threshold is a guess, not a recognition.
    if (player_.playing() && player_.tag() == "preview:" + mp->id) {
      player_.set_rate(rate);
      set_orientation();
    } else if (!player_.playing() && !(e.distance > e.threshold)) {
      player_.play(std::make_shared<avatar_clip>(clip->clip), "preview:" + mp->id, e.t, rate, false);
      set_orientation();
    }
    return;
  }
  // recognized: synthesize the clip's style from the gesture's own orientation curves
  std::shared_ptr<avatar_clip> motion;
  const Eigen::MatrixXd curves = gesture_curves(e.start_t, e.end_t);
  synthesis_settings s;
  s.operation = mp->operation;
  s.alpha = mp->alpha;
  s.components = mp->components;
  s.gain = mp->amplitude ? clamp_or(e.amplitude, 0.0, 3.0, 1.0) : 1.0;
  try {
    if (curves.cols() < 4) throw std::invalid_argument("too few motion samples in the gesture");
    motion = std::make_shared<avatar_clip>(
        synthesize(clip->clip, mp->bones, curves, database_.limits(), s).motion);
    host().count("synthesized");
  } catch (const std::exception& ex) {
    host().count("plain_playback", "no_gesture_components");
    host().debug(std::string("playing the clip unchanged: ") + ex.what());
    motion = std::make_shared<avatar_clip>(clip->clip);
  }
  const bool same = player_.playing() && player_.tag() == "preview:" + mp->id;
  player_.play(std::move(motion), mp->id, e.t, rate, same);
  set_orientation();
}

void ica_stage::emit_pose(double t) {
  last_t_ = t;
  const avatar_frame f = player_.advance(t);
  for (int k = 0; k < bone_count; ++k) {
    const quat& q = f.rotation[k];
    rotations_[k] = {q.w(), q.x(), q.y(), q.z()};
  }
  mar_pose_frame frame{};
  frame.t = t;
  frame.seq = seq_++;
  frame.skeleton = &avatar_mar_skeleton();
  for (int k = 0; k < 3; ++k) frame.root[k] = f.root[k];
  frame.bone_count = bone_count;
  frame.rotations = reinterpret_cast<const double(*)[4]>(rotations_.data());
  host().emit(frame);
}

void ica_stage::tick(double now) {
  if (last_motion_host_ >= 0.0 && now - last_motion_host_ < idle_after_) {
    last_tick_host_ = now;
    return;
  }
  const double dt = last_tick_host_ < 0.0 ? 0.0 : std::clamp(now - last_tick_host_, 0.0, 0.5);
  last_tick_host_ = now;
  // After a real sample, an idle pose is stamped with that sample's time plus the host time since
  // it came: a client's timeline keeps real time, not the pace of the ticks.
  emit_pose(last_motion_host_ >= 0.0 ? last_motion_t_ + (now - last_motion_host_) : last_t_ + dt);
}

bool ica_stage::reset_pose(reset_mode mode, const char* why) {
  if (!puppet_reference_.reset(mode)) return false;
  const char* name = mode == reset_mode::full ? "full" : "heading";
  host().count("resets", name);
  host().info(fmt::format("{} reset ({})", name, why));
  return true;
}

void ica_stage::add_routes() {
  sdk::rest_service& r = rest();
  // Re-centres puppetry on the hand as it is now: {"mode": "heading"} (its turn about the
  // vertical) or {"mode": "full"} (its whole orientation), blended in over reset_blend.
  r.add("POST", "/api/pose/reset", true, [this](const http_request& q) {
    const nlohmann::json body = q.json_object();
    for (const auto& [key, value] : body.items())
      if (key != "mode") throw http_error(422, "unknown field", key);
    const nlohmann::json mode_name = body.value("mode", nlohmann::json("heading"));
    const auto mode = mode_name.is_string() ? parse_reset_mode(mode_name.get<std::string>()) : std::nullopt;
    if (!mode) throw http_error(422, "invalid mode", "mode must be \"heading\" or \"full\"");
    if (!reset_pose(*mode, "REST"))
      throw http_error(409, "no hand orientation yet", "no motion sample has arrived since the start");
    return http_response::json({{"mode", mode_name}, {"blend_s", puppet_reference_.blend()}});
  });
  r.add("GET", "/api/clips", false, [this](const http_request&) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [name, e] : database_.clips()) list.push_back(motion_database::describe(e));
    return http_response::json({{"clips", list}});
  });
  r.add("GET", "/api/clips/{name}", false, [this](const http_request& q) {
    const clip_entry* e = database_.find(std::string(q.param("name")));
    if (!e) throw http_error(404, "no such clip", std::string(q.param("name")));
    if (query_value(q.target, "format") == "bvh")
      return http_response{200, "text/plain", write_bvh(to_bvh(e->clip))};
    return http_response::json(motion_database::describe(*e));
  });
  r.add(
      "POST", "/api/clips", true,
      [this](const http_request& q) {
        const std::string name = query_value(q.target, "name");
        if (name.empty()) throw http_error(400, "missing clip name", "give it as ?name=");
        if (!motion_database::valid_name(name))
          throw http_error(400, "invalid clip name", "letters, digits, _ and -, at most 64");
        const clip_entry* old = database_.find(name);
        if (old && query_value(q.target, "replace") != "true")
          throw http_error(409, "clip exists", name + " (add ?replace=true to replace it)");
        if (old && old->origin != "uploaded") throw http_error(409, "clip is bundled", name);
        try {
          const clip_entry& e = database_.add(name, std::string(q.body), "uploaded");
          return http_response::json(motion_database::describe(e), old ? 200 : 201);
        } catch (const bvh_error& ex) {
          throw http_error(422, "invalid BVH", {{"line", ex.line()}, {"message", ex.what()}});
        } catch (const std::invalid_argument& ex) {
          throw http_error(422, "cannot retarget the clip", ex.what());
        }
      },
      "");  // any type: BVH text (the viewer sends text/plain, curl form-encoded)
  r.add("DELETE", "/api/clips/{name}", true, [this](const http_request& q) {
    const std::string name(q.param("name"));
    const clip_entry* e = database_.find(name);
    if (!e) throw http_error(404, "no such clip", name);
    if (e->origin != "uploaded") throw http_error(409, "clip is bundled", name);
    if (mappings_.uses_clip(name)) throw http_error(409, "clip is used by a mapping", name);
    database_.remove(name);
    return http_response{204, "application/json", ""};
  });
  r.add("GET", "/api/mappings", false, [this](const http_request&) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [id, m] : mappings_.all()) list.push_back(to_json(m));
    // The joint groups a mapping's "joints" may name, beside the bones themselves.
    nlohmann::json groups = nlohmann::json::object();
    for (const auto& [name, members] : joint_groups()) {
      nlohmann::json bones = nlohmann::json::array();
      for (int b : members) bones.push_back(avatar_bones()[b].name);
      groups[name] = bones;
    }
    return http_response::json({{"mappings", list}, {"groups", groups}});
  });
  r.add("POST", "/api/mappings", true, [this](const http_request& q) {
    mapping m = parse_mapping(q.json(), database_);
    if (m.id.empty()) m.id = mappings_.next_id();
    if (mappings_.find(m.id)) throw http_error(409, "mapping exists", m.id);
    mappings_.put(m);
    return http_response::json(to_json(m), 201);
  });
  r.add("GET", "/api/mappings/{id}", false, [this](const http_request& q) {
    const mapping* m = mappings_.find(std::string(q.param("id")));
    if (!m) throw http_error(404, "no such mapping", std::string(q.param("id")));
    return http_response::json(to_json(*m));
  });
  r.add("PUT", "/api/mappings/{id}", true, [this](const http_request& q) {
    const std::string id(q.param("id"));
    if (!mappings_.find(id)) throw http_error(404, "no such mapping", id);
    nlohmann::json body = q.json();
    if (body.is_object() && body.contains("id") && body["id"] != id)
      throw http_error(422, "invalid mapping", "id: does not match the path");
    mapping m = parse_mapping(body, database_);
    m.id = id;
    mappings_.put(m);
    return http_response::json(to_json(m));
  });
  r.add("DELETE", "/api/mappings/{id}", true, [this](const http_request& q) {
    const std::string id(q.param("id"));
    if (!mappings_.remove(id)) throw http_error(404, "no such mapping", id);
    return http_response{204, "application/json", ""};
  });
}

}  // namespace marionette::synthesizer
