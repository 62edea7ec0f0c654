#include "quell/planner/link_rapids.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "quell/core/validate.hpp"

namespace quell::planner {

namespace {

std::string move_name(std::size_t index, const ToolpathMove& move) {
  std::string s = "move " + std::to_string(index);
  if (move.source_line > 0) s += " (G-code line " + std::to_string(move.source_line) + ")";
  return s;
}

// The first fixture a cutting segment touches: a line exactly, an arc through chords whose
// sagitta stays below `sagitta_m`.
std::optional<std::size_t> segment_collision(const CollisionWorld& world,
                                             const geometry::Segment& seg, double sagitta_m) {
  if (!seg.is_arc()) return world.first_collision(seg.start(), seg.end());
  const geometry::Arc& arc = seg.as_arc();
  // Chord of angle a has sagitta R (1 - cos(a / 2)).
  const double max_angle = 2.0 * std::acos(std::max(-1.0, 1.0 - sagitta_m / arc.radius_m));
  const auto chords = static_cast<std::size_t>(
      std::max(1.0, std::ceil(std::abs(arc.sweep_rad) / std::max(max_angle, 1e-9))));
  geometry::Point a = seg.start();
  for (std::size_t k = 1; k <= chords; ++k) {
    const geometry::Point b =
        k == chords
            ? seg.end()
            : seg.point_at(seg.length_m() * static_cast<double>(k) / static_cast<double>(chords));
    if (auto hit = world.first_collision(a, b)) return hit;
    a = b;
  }
  return std::nullopt;
}

}  // namespace

Expected<LinkedToolpath> link_rapids(const Toolpath& toolpath, const CollisionWorld& world,
                                     const LinkOptions& options, BlockedRapids blocked) {
  constexpr const char* kWhere = "planner::link_rapids";
  const double sagitta = world.clearance_m() > 0.0 ? 0.5 * world.clearance_m() : 1e-6;
  LinkedToolpath out{Toolpath(toolpath.start()), 0, 0, 0};
  const auto& moves = toolpath.moves();
  const auto& dwells = toolpath.dwells();
  std::size_t next_dwell = 0;
  auto emit_dwells = [&](std::size_t before) {
    while (next_dwell < dwells.size() && dwells[next_dwell].before_move == before)
      out.toolpath.dwell(dwells[next_dwell++].duration_s);
  };
  for (std::size_t i = 0; i < moves.size(); ++i) {
    emit_dwells(i);
    const ToolpathMove& m = moves[i];
    if (m.kind == MoveKind::kFeed) {
      if (auto hit = segment_collision(world, m.segment, sagitta))
        fail_input(kWhere, "cutting " + move_name(i, m) + " from (" +
                               format_number(m.segment.start().x()) + ", " +
                               format_number(m.segment.start().y()) + ") m touches fixture '" +
                               world.fixtures()[*hit].name + "' (tool radius " +
                               format_number(world.tool_radius_m()) + " m + clearance " +
                               format_number(world.clearance_m()) + " m)");
      out.toolpath.feed(m.segment, m.feed_m_s, m.source_line);
      continue;
    }
    const auto hit = world.first_collision(m.segment.start(), m.segment.end());
    if (!hit) {
      out.toolpath.rapid_to(m.segment.end(), m.source_line);
      ++out.rapids_straight;
      continue;
    }
    if (blocked == BlockedRapids::kReject)
      return no_solution("the straight rapid " + move_name(i, m) + " touches fixture '" +
                         world.fixtures()[*hit].name + "' (a planned link would go around it)");
    LinkOptions o = options;
    o.straight_first = false;
    auto link = plan_link(world, m.segment.start(), m.segment.end(), o);
    if (!link) return no_solution("rapid " + move_name(i, m) + ": " + link.error().reason);
    for (const geometry::Segment& s : link->path.segments())
      out.toolpath.rapid_to(s.end(), m.source_line);
    ++out.rapids_planned;
    out.link_iterations += link->iterations;
  }
  emit_dwells(moves.size());
  return out;
}

}  // namespace quell::planner
