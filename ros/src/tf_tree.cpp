#include "vsep/ros1/tf_tree.hpp"

#include <algorithm>
#include <cstdio>

#include "vsep/ros1/messages.hpp"

namespace vsep::ros1 {
namespace {

std::string strip_slash(const std::string& f) {
  return !f.empty() && f[0] == '/' ? f.substr(1) : f;  // tf2 ignores a leading slash
}

std::string secs(int64_t ns) {
  char b[48];
  std::snprintf(b, sizeof b, "%.9f", static_cast<double>(ns) / 1e9);
  return b;
}

}  // namespace

void TfTree::add(const TransformMsg& t, bool is_static) {
  const std::string parent = strip_slash(t.header.frame_id);
  const std::string child = strip_slash(t.child_frame_id);
  if (parent.empty() || child.empty())
    throw MessageError("a transform has an empty frame id (parent '" + parent + "', child '" +
                       child + "')");
  if (parent == child) throw MessageError("a transform from '" + child + "' to itself");
  Sample s;
  s.t_ns = t.header.stamp_ns;
  (void)pose(t);  // validates
  s.translation = t.translation;
  s.rotation = t.rotation;
  auto [it, inserted] = links_.try_emplace(child);
  Link& l = it->second;
  if (inserted) {
    l.parent = parent;
    l.is_static = is_static;
  } else if (l.parent != parent || l.is_static != is_static) {
    ++conflicts_;
    return;
  }
  if (is_static) {
    l.samples.assign(1, s);  // the latest static transform holds
    return;
  }
  // In time order (a bag's /tf is nearly sorted: the insertion is at the end but for the rare
  // message recorded late); a second sample at the same stamp replaces the first.
  const auto pos = std::lower_bound(l.samples.begin(), l.samples.end(), s.t_ns,
                                    [](const Sample& a, int64_t v) { return a.t_ns < v; });
  if (pos != l.samples.end() && pos->t_ns == s.t_ns)
    *pos = s;
  else
    l.samples.insert(pos, s);
}

bool TfTree::has_frame(const std::string& frame) const {
  const std::string f = strip_slash(frame);
  if (links_.count(f) > 0) return true;
  return std::any_of(links_.begin(), links_.end(),
                     [&](const auto& kv) { return kv.second.parent == f; });
}

std::string TfTree::describe() const {
  std::string out;
  for (const auto& [child, l] : links_)
    out += (out.empty() ? "" : ", ") + l.parent + " -> " + child + (l.is_static ? " (static)" : "");
  return out.empty() ? "no transforms" : out;
}

std::vector<std::string> TfTree::ancestors(const std::string& frame) const {
  std::vector<std::string> chain{frame};
  for (auto it = links_.find(frame); it != links_.end(); it = links_.find(it->second.parent)) {
    if (std::find(chain.begin(), chain.end(), it->second.parent) != chain.end()) break;  // loop
    chain.push_back(it->second.parent);
  }
  return chain;
}

TfTree::Lookup TfTree::at(const std::string& child, const Link& l, int64_t t,
                          double max_gap_s) const {
  Lookup out;
  if (l.is_static) {
    out.pose = pose_from(l.samples[0].translation, l.samples[0].rotation);
    return out;
  }
  const std::vector<Sample>& s = l.samples;
  const auto hi = std::lower_bound(s.begin(), s.end(), t,
                                   [](const Sample& a, int64_t v) { return a.t_ns < v; });
  if (hi != s.end() && hi->t_ns == t) {
    out.pose = pose_from(hi->translation, hi->rotation);
    return out;
  }
  const std::string link = l.parent + " -> " + child;
  if (hi == s.begin() || hi == s.end()) {
    out.error = link + " is known from " + secs(s.front().t_ns) + " to " + secs(s.back().t_ns) +
                " s, not at " + secs(t) + " s (no extrapolation)";
    return out;
  }
  const Sample& b = *hi;
  const Sample& a = *(hi - 1);
  const double gap = static_cast<double>(b.t_ns - a.t_ns) / 1e9;
  if (gap > max_gap_s) {
    out.error = link + " has no sample between " + secs(a.t_ns) + " and " + secs(b.t_ns) +
                " s, a gap over " + std::to_string(max_gap_s) + " s";
    return out;
  }
  const double r = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  out.pose = pose_from(a.translation + r * (b.translation - a.translation),
                       a.rotation.normalized().slerp(r, b.rotation.normalized()));
  return out;
}

TfTree::Lookup TfTree::lookup(const std::string& target_in, const std::string& source_in,
                              int64_t stamp_ns, double max_gap_s) const {
  const std::string target = strip_slash(target_in), source = strip_slash(source_in);
  Lookup out;
  if (target == source) {
    out.pose = Pose::Identity();
    return out;
  }
  const std::vector<std::string> up_s = ancestors(source), up_t = ancestors(target);
  // The nearest common ancestor.
  std::size_t i_s = up_s.size();
  std::size_t i_t = 0;
  for (std::size_t i = 0; i < up_s.size() && i_s == up_s.size(); ++i)
    for (std::size_t j = 0; j < up_t.size(); ++j)
      if (up_s[i] == up_t[j]) {
        i_s = i;
        i_t = j;
        break;
      }
  if (i_s == up_s.size()) {
    out.error = "no chain of transforms from '" + target + "' to '" + source + "' (" +
                (has_frame(source) ? "" : "'" + source + "' is in no transform; ") +
                (has_frame(target) ? "" : "'" + target + "' is in no transform; ") +
                "the links: " + describe() + ")";
    return out;
  }
  // T_common_frame for the chain frames[0..n): composed root-most link first.
  auto from_common = [&](const std::vector<std::string>& up, std::size_t n) -> Lookup {
    Lookup r;
    for (std::size_t k = n; k-- > 0;) {
      Lookup link = at(up[k], links_.at(up[k]), stamp_ns, max_gap_s);
      if (!link.pose) return link;
      r.pose = r.pose ? Pose(*r.pose * *link.pose) : *link.pose;
    }
    if (!r.pose) r.pose = Pose::Identity();
    return r;
  };
  Lookup c_s = from_common(up_s, i_s);
  if (!c_s.pose) return c_s;
  if (i_t == 0) return c_s;  // target is the common ancestor (e.g. the world)
  Lookup c_t = from_common(up_t, i_t);
  if (!c_t.pose) return c_t;
  out.pose = c_t.pose->inverse(Eigen::Isometry) * *c_s.pose;
  return out;
}

}  // namespace vsep::ros1
