#include "vsep/ros1/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "vsep/io/mission_config.hpp"
#include "vsep/ros1/bag_io.hpp"
#include "vsep/ros1/messages.hpp"
#include "vsep/ros1/tf_tree.hpp"

namespace vsep::ros1 {
namespace {

std::string stamp_text(int64_t ns) {
  char b[48];
  std::snprintf(b, sizeof b, "%lld.%09lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>(ns % 1000000000));
  return b;
}

std::string where(const std::string& topic, int64_t ns) {
  return topic + " at stamp " + stamp_text(ns) + " s";
}

std::string topics_text(const std::vector<TopicInfo>& topics) {
  std::string out;
  for (const TopicInfo& t : topics)
    out += (out.empty() ? "" : ", ") + t.topic + " (" + t.datatype + ", " +
           std::to_string(t.messages) + ")";
  return out.empty() ? "none" : out;
}

/// Checks that `topic` has `datatype`; returns its number of messages.
std::size_t check_topic(const std::vector<TopicInfo>& topics, const std::string& topic,
                        const std::string& datatype, bool required, const std::string& flag) {
  for (const TopicInfo& t : topics)
    if (t.topic == topic) {
      if (t.datatype != datatype)
        throw ReplayError(topic + " holds " + t.datatype + ", not " + datatype + " (" + flag + ")");
      if (required && t.messages == 0) break;
      return t.messages;
    }
  if (required)
    throw ReplayError("no " + datatype + " messages on " + topic + " (" + flag +
                      " names the topic); the bag's topics: " + topics_text(topics));
  return 0;
}

bool same_camera(const CameraInfoMsg& a, const CameraInfoMsg& b) {
  return a.width == b.width && a.height == b.height && a.K == b.K && a.D == b.D &&
         a.header.frame_id == b.header.frame_id;
}

struct DepthRef {
  int64_t stamp = 0;
  std::string frame_id;
  std::size_t ordinal = 0;  // its place among the depth messages in read order
  int colour = -1;          // the ordinal of its colour image
};

/// The heading of a frame: yaw of its x axis (a body) or of its z axis (an optical frame).
State4 state_of(const Pose& T, bool optical) {
  const Vec3d axis = optical ? T.linear().col(2) : T.linear().col(0);
  return {T.translation(), std::atan2(axis.y(), axis.x())};
}

}  // namespace

std::optional<std::string> adopt_camera(MissionConfig& c, const PinholeIntrinsics& K) {
  c.engine.camera.intrinsics = K.scaled(1.0 / c.engine.camera.frame_scale);
  const double fov_h = K.fov_h_rad(), fov_v = K.fov_v_rad();
  const double tol = 2.0 * M_PI / 180.0;
  if (std::abs(fov_h - c.engine.camera.fov_horizontal_rad) <= tol &&
      std::abs(fov_v - c.engine.camera.fov_vertical_rad) <= tol)
    return std::nullopt;
  char b[320];
  std::snprintf(b, sizeof b,
                "the planner's field of view (camera.fov_deg) is %.1f x %.1f deg, the camera's "
                "%.1f x %.1f (vertical x horizontal); --set camera.fov_deg=[%.1f, %.1f] plans "
                "with the camera's",
                c.engine.camera.fov_vertical_rad * 180 / M_PI,
                c.engine.camera.fov_horizontal_rad * 180 / M_PI, fov_v * 180 / M_PI,
                fov_h * 180 / M_PI, fov_v * 180 / M_PI, fov_h * 180 / M_PI);
  return std::string(b);
}

ReplayResult replay(const ReplayOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  ReplayResult out;
  std::unique_ptr<BagReader> reader;
  try {
    reader = std::make_unique<BagReader>(o.bag.string());
  } catch (const BagError& e) {
    throw ReplayError(e.what());
  }
  const BagReader& bag = *reader;
  try {
    const std::vector<TopicInfo> topics = bag.topics();
    // The mission a vsep recording carries.
    MissionConfig base;
    base.engine.camera.frame_scale = 1.0;
    std::optional<Aabb> recorded_bounds;
    std::string saliency_topic = o.topics.saliency;
    if (check_topic(topics, kMissionTopic, kStringType, false, kMissionTopic) > 0) {
      std::string doc;
      bag.read({kMissionTopic}, [&](const BagMessage& m) {
        if (doc.empty()) doc = m.text();
      });
      try {
        const nlohmann::json j = nlohmann::json::parse(doc);
        if (j.value("format", "") != kMissionFormat)
          throw ReplayError(std::string(kMissionTopic) + " is not a '" + kMissionFormat +
                            "' document");
        base = io::parse_mission_config(j.at("config_yaml").get<std::string>(),
                                        o.bag.string() + ":" + kMissionTopic);
        const auto& b = j.at("bounds");
        Aabb a;
        for (int i = 0; i < 3; ++i) {
          a.min[i] = b.at("min").at(i).get<double>();
          a.max[i] = b.at("max").at(i).get<double>();
        }
        recorded_bounds = a;
        out.stamp_offset_s = j.at("stamp_offset_s").get<double>();
        if (saliency_topic.empty()) saliency_topic = j.value("saliency_topic", "");
        out.from_vsep_mission = true;
      } catch (const nlohmann::json::exception& e) {
        throw ReplayError(o.bag.string() + ": " + kMissionTopic +
                          " is not a valid vsep mission record: " + e.what());
      }
    }
    out.config = io::load_mission_configs(o.configs, o.sets, base);
    MissionConfig& c = out.config;
    if (o.bounds) {
      c.engine.map.bounds = *o.bounds;
    } else if (recorded_bounds) {
      c.engine.map.bounds = *recorded_bounds;
    } else {
      throw ReplayError(
          "--bounds MINX,MINY,MINZ,MAXX,MAXY,MAXZ is needed: the volume to map (V^E, metres, "
          "in the world frame '" +
          o.world_frame + "'); only a bag recorded by vsep carries it");
    }
    c.engine.threads = o.threads;

    {  // one topic per role, or pass 2 could not tell the images apart
      std::set<std::string> roles{o.topics.depth, o.topics.colour, o.topics.camera_info};
      if (!saliency_topic.empty()) roles.insert(saliency_topic);
      if (roles.size() != (saliency_topic.empty() ? 3u : 4u))
        throw ReplayError("the depth, colour, camera info and saliency topics must differ (" +
                          o.topics.depth + ", " + o.topics.colour + ", " + o.topics.camera_info +
                          ", " + saliency_topic + ")");
    }
    // Pass 1: the camera info, the transforms, the image stamps.
    out.counts.depth_messages =
        check_topic(topics, o.topics.depth, kImageType, true, "--depth-topic");
    out.counts.colour_messages =
        check_topic(topics, o.topics.colour, kImageType, true, "--colour-topic");
    out.counts.camera_info_messages =
        check_topic(topics, o.topics.camera_info, kCameraInfoType, true, "--camera-info-topic");
    if (!saliency_topic.empty())
      out.counts.saliency_messages =
          check_topic(topics, saliency_topic, kImageType, true, "--saliency-topic");
    check_topic(topics, "/tf", kTfType, false, "/tf");
    check_topic(topics, "/tf_static", kTfType, false, "/tf_static");

    std::optional<CameraInfoMsg> info;
    TfTree tf;
    std::vector<DepthRef> depth;
    std::vector<int64_t> colour;
    std::map<int64_t, std::size_t> saliency_at;  // stamp -> the first saliency image's ordinal
    std::size_t saliency_read = 0;
    {
      std::vector<std::string> wanted{o.topics.depth, o.topics.colour, o.topics.camera_info, "/tf",
                                      "/tf_static"};
      if (!saliency_topic.empty()) wanted.push_back(saliency_topic);
      bag.read(wanted, [&](const BagMessage& m) {
        const std::string& topic = m.topic();
        if (topic == "/tf" || topic == "/tf_static") {
          const bool is_static = topic == "/tf_static";
          (is_static ? out.counts.tf_static_messages : out.counts.tf_messages) += 1;
          for (const TransformMsg& t : m.transforms()) {
            try {
              tf.add(t, is_static);
            } catch (const MessageError& e) {
              throw ReplayError(where(topic, t.header.stamp_ns) + ": " + t.header.frame_id +
                                " -> " + t.child_frame_id + ": " + e.what());
            }
          }
        } else if (topic == o.topics.camera_info) {
          const CameraInfoMsg ci = m.camera_info();
          if (!info) {
            info = ci;
          } else if (!same_camera(*info, ci)) {
            throw ReplayError(where(topic, ci.header.stamp_ns) +
                              ": the camera info changed (size, K, D or frame); vsep replays "
                              "one camera with fixed intrinsics");
          }
        } else if (topic == o.topics.depth) {
          const Header h = m.header();
          depth.push_back({h.stamp_ns, h.frame_id, depth.size(), -1});
        } else if (topic == o.topics.colour) {
          colour.push_back(m.header().stamp_ns);
        } else if (topic == saliency_topic) {
          saliency_at.try_emplace(m.header().stamp_ns, saliency_read++);
        }
      });
    }
    if (!info)
      throw ReplayError("no sensor_msgs/CameraInfo messages on " + o.topics.camera_info +
                        " (--camera-info-topic)");
    try {
      out.intrinsics = intrinsics(*info, o.assume_rectified);
    } catch (const MessageError& e) {
      throw ReplayError(where(o.topics.camera_info, info->header.stamp_ns) + ": " + e.what());
    }
    // A depth image without a frame id is in its camera info's frame (some drivers leave the
    // image's empty).
    for (DepthRef& d : depth)
      if (d.frame_id.empty()) d.frame_id = info->header.frame_id;
    if (tf.conflicts() > 0)
      out.notes.push_back(std::to_string(tf.conflicts()) +
                          " transforms gave a frame a second parent and were ignored");

    // Pairing: each depth image (by stamp) with the nearest unused colour image in tolerance.
    std::stable_sort(depth.begin(), depth.end(),
                     [](const DepthRef& a, const DepthRef& b) { return a.stamp < b.stamp; });
    std::vector<int> order(colour.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return colour[a] < colour[b]; });
    std::vector<uint8_t> used(colour.size(), 0);
    const int64_t tol_ns = std::llround(o.sync_tolerance_s * 1e9);
    for (DepthRef& d : depth) {
      const int64_t t = d.stamp;
      auto it = std::lower_bound(order.begin(), order.end(), d.stamp,
                                 [&](int i, int64_t s) { return colour[i] < s; });
      int best = -1;
      int64_t best_dt = tol_ns + 1;
      for (auto k = it; k != order.end(); ++k) {  // later colour images
        const int64_t dt = colour[*k] - t;
        if (dt > tol_ns) break;
        if (!used[*k] && dt < best_dt) best = *k, best_dt = dt;
        if (!used[*k]) break;
      }
      for (auto k = it; k != order.begin();) {  // earlier ones
        --k;
        const int64_t dt = t - colour[*k];
        if (dt > tol_ns) break;
        if (!used[*k] && dt < best_dt) best = *k, best_dt = dt;
        if (!used[*k]) break;
      }
      if (best >= 0) {
        d.colour = best;
        used[best] = 1;
      }
    }
    out.counts.colour_unused =
        static_cast<std::size_t>(std::count(used.begin(), used.end(), uint8_t{0}));

    // Which depth frames will be integrated: paired, posed, stamps increasing.
    struct Frame {
      std::size_t depth;  // index into `depth` (stamp order)
      Pose T_W_C;
    };
    std::vector<Frame> frames;
    // Pass 2 finds each frame's messages by their ordinals (the read order is the same), not
    // by stamp, so that a second image with the same stamp cannot stand in for the first.
    std::map<std::size_t, std::size_t> frame_of_depth, frame_of_colour, frame_of_saliency;
    int64_t last = 0;
    bool any = false;
    for (std::size_t i = 0; i < depth.size(); ++i) {
      const DepthRef& d = depth[i];
      if (d.colour < 0) {
        ++out.counts.depth_without_colour;
        if (out.counts.depth_without_colour == 1)
          out.notes.push_back(where(o.topics.depth, d.stamp) + ": no colour image on " +
                              o.topics.colour + " within " + std::to_string(o.sync_tolerance_s) +
                              " s (--sync-tolerance)");
        continue;
      }
      if (!saliency_topic.empty() && saliency_at.count(d.stamp) == 0) {
        ++out.counts.without_saliency;
        continue;
      }
      if (any && !(last < d.stamp)) {
        ++out.counts.stamp_not_later;
        continue;
      }
      const TfTree::Lookup p = tf.lookup(o.world_frame, d.frame_id, d.stamp, o.tf_max_gap_s);
      if (!p.pose) {
        ++out.counts.without_pose;
        if (out.counts.without_pose <= 3)
          out.notes.push_back(where(o.topics.depth, d.stamp) + ": no pose of '" + d.frame_id +
                              "' in '" + o.world_frame + "': " + p.error);
        continue;
      }
      frame_of_depth[d.ordinal] = frames.size();
      frame_of_colour[static_cast<std::size_t>(d.colour)] = frames.size();
      if (!saliency_topic.empty()) frame_of_saliency[saliency_at.at(d.stamp)] = frames.size();
      frames.push_back({i, *p.pose});
      last = d.stamp;
      any = true;
    }
    if (frames.empty()) {
      std::string why = out.notes.empty() ? "" : ": " + out.notes.front();
      throw ReplayError("none of the " + std::to_string(depth.size()) +
                        " depth images can be used" + why);
    }
    out.camera_frame = depth[frames.front().depth].frame_id;

    // The engine: V^E and the config from above, the camera from the camera info.
    if (std::optional<std::string> note = adopt_camera(c, out.intrinsics))
      out.notes.push_back(*note);
    Engine engine(c.engine);

    // --plan-at counts from the first usable depth image's stamp (the flight's start).
    const double start_s = to_seconds(depth[frames.front().depth].stamp);
    std::vector<double> plan_at = o.plan_at;
    std::sort(plan_at.begin(), plan_at.end());
    std::size_t next_plan = 0;
    auto plan = [&](double after_s) {
      ReplayPlan p;
      p.t_s = after_s;
      const double at_s = start_s + after_s;
      p.stamp_s = at_s;
      p.frames_before = out.counts.integrated;
      const int64_t ns = std::llround(at_s * 1e9);
      TfTree::Lookup body = tf.lookup(o.world_frame, o.base_frame, ns, o.tf_max_gap_s);
      if (body.pose) {
        p.state = state_of(*body.pose, false);
        p.pose_from = o.base_frame;
      } else {
        TfTree::Lookup cam = tf.lookup(o.world_frame, out.camera_frame, ns, o.tf_max_gap_s);
        if (!cam.pose) {
          p.error = "no pose of '" + o.base_frame + "' (" + body.error + ") or of '" +
                    out.camera_frame + "' (" + cam.error + ") at that stamp";
          out.plans.push_back(p);
          return;
        }
        p.state = state_of(*cam.pose, true);
        p.pose_from = out.camera_frame + " (no '" + o.base_frame + "' in the transforms)";
      }
      p.result = engine.plan({p.state, at_s - out.stamp_offset_s});
      out.plans.push_back(std::move(p));
    };

    // Pass 2: decode and integrate in depth-stamp order (a colour or depth image that comes
    // first in the bag waits for its partner).
    const std::size_t keep_every =
        o.saliency_frames > 0
            ? std::max<std::size_t>(1, frames.size() / static_cast<std::size_t>(o.saliency_frames))
            : 0;
    std::map<std::size_t, std::shared_ptr<const ImageMsg>> depth_msg, colour_msg, saliency_msg;
    std::size_t next = 0;
    double explored = 0.0;
    auto integrate_ready = [&] {
      while (next < frames.size() && depth_msg.count(next) && colour_msg.count(next) &&
             (saliency_topic.empty() || saliency_msg.count(next))) {
        const Frame& fr = frames[next];
        const ImageMsg& dm = *depth_msg[next];
        const ImageMsg& cm = *colour_msg[next];
        const double t = to_seconds(dm.header.stamp_ns);
        while (next_plan < plan_at.size() && start_s + plan_at[next_plan] < t)
          plan(plan_at[next_plan++]);
        CameraFrame frame;
        try {
          frame.depth_m = depth_metres(dm);
        } catch (const MessageError& e) {
          throw ReplayError(where(o.topics.depth, dm.header.stamp_ns) + ": " + e.what());
        }
        try {
          frame.bgr = colour_bgr(cm);
        } catch (const MessageError& e) {
          throw ReplayError(where(o.topics.colour, cm.header.stamp_ns) + ": " + e.what());
        }
        if (frame.depth_m.cols != out.intrinsics.width ||
            frame.depth_m.rows != out.intrinsics.height)
          throw ReplayError(
              where(o.topics.depth, dm.header.stamp_ns) + ": the image is " +
              std::to_string(frame.depth_m.cols) + "x" + std::to_string(frame.depth_m.rows) +
              ", its camera info (" + o.topics.camera_info + ") says " +
              std::to_string(out.intrinsics.width) + "x" + std::to_string(out.intrinsics.height));
        if (frame.bgr.size() != frame.depth_m.size())
          throw ReplayError(
              where(o.topics.colour, cm.header.stamp_ns) + ": the colour image is " +
              std::to_string(frame.bgr.cols) + "x" + std::to_string(frame.bgr.rows) +
              " and the depth image " + std::to_string(frame.depth_m.cols) + "x" +
              std::to_string(frame.depth_m.rows) +
              "; vsep needs colour registered to depth (the same size and intrinsics, as a "
              "depth camera's aligned topics publish, e.g. aligned_depth_to_color)");
        if (!saliency_topic.empty()) {
          try {
            frame.saliency = mono8(*saliency_msg[next]);
          } catch (const MessageError& e) {
            throw ReplayError(where(saliency_topic, dm.header.stamp_ns) + ": " + e.what());
          }
          if (frame.saliency.size() != frame.depth_m.size())
            throw ReplayError(where(saliency_topic, dm.header.stamp_ns) +
                              ": the saliency image's size differs from the depth image's");
        }
        frame.K = out.intrinsics;
        frame.T_W_C = fr.T_W_C;
        frame.stamp_s = t - out.stamp_offset_s;
        const FrameResult r = engine.integrate(frame);
        if (r.ok()) {
          explored = r.explored_fraction;
          if (out.counts.integrated == 0) out.first_stamp_s = t;
          out.last_stamp_s = t;
          out.camera_path.push_back(state_of(fr.T_W_C, true));
          if (keep_every > 0 && out.counts.integrated % keep_every == 0) {
            out.saliency_images.push_back(engine.last_saliency());
            out.saliency_frame_index.push_back(out.counts.integrated);
          }
          ++out.counts.integrated;
        } else {
          ++out.counts.rejected[to_string(r.status)];
          if (out.counts.rejected[to_string(r.status)] == 1)
            out.notes.push_back(where(o.topics.depth, dm.header.stamp_ns) +
                                ": rejected: " + to_string(r.status) + ": " + r.message);
        }
        depth_msg.erase(next);
        colour_msg.erase(next);
        saliency_msg.erase(next);
        ++next;
        if (o.progress) o.progress(next, frames.size(), t, explored);
      }
    };
    {
      std::vector<std::string> wanted{o.topics.depth, o.topics.colour};
      if (!saliency_topic.empty()) wanted.push_back(saliency_topic);
      std::size_t read_depth = 0, read_colour = 0, read_saliency = 0;
      bag.read(wanted, [&](const BagMessage& m) {
        const std::string& topic = m.topic();
        const bool is_depth = topic == o.topics.depth, is_colour = topic == o.topics.colour;
        const std::size_t ordinal = is_depth    ? read_depth++
                                    : is_colour ? read_colour++
                                                : read_saliency++;
        const auto& frame_of = is_depth    ? frame_of_depth
                               : is_colour ? frame_of_colour
                                           : frame_of_saliency;
        const auto f = frame_of.find(ordinal);
        if (f == frame_of.end() || f->second < next) return;  // not used
        (is_depth    ? depth_msg
         : is_colour ? colour_msg
                     : saliency_msg)[f->second] = std::make_shared<const ImageMsg>(m.image());
        integrate_ready();
      });
    }
    if (next < frames.size()) {  // a message pass 1 saw did not come back: the bag changed?
      const DepthRef& d = depth[frames[next].depth];
      throw ReplayError(where(o.topics.depth, d.stamp) + ": its " +
                        (depth_msg.count(next) == 0    ? "depth"
                         : colour_msg.count(next) == 0 ? "colour"
                                                       : "saliency") +
                        " image was not read back in the second pass over the bag");
    }
    while (next_plan < plan_at.size())
      plan(plan_at[next_plan++]);
    out.counts.paired = depth.size() - out.counts.depth_without_colour;
    out.map = engine.map_snapshot();
  } catch (const BagError& e) {
    throw ReplayError(e.what());
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace vsep::ros1
