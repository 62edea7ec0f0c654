#pragma once
/// Cuts joined by collision-free links: every rapid move (G0) of a toolpath is replaced by a
/// link planned among the fixtures (links.hpp), and every cutting move is checked against them
/// (docs/planner.md, "Fixtures in a job").

#include <cstddef>

#include "quell/core/expected.hpp"
#include "quell/planner/links.hpp"
#include "quell/planner/toolpath.hpp"

namespace quell::planner {

struct LinkedToolpath {
  Toolpath toolpath;                ///< the input with each blocked rapid replaced by its link
  std::size_t rapids_straight = 0;  ///< rapid moves already free (kept as they are)
  std::size_t rapids_planned = 0;   ///< rapid moves replaced by a planned link
  std::size_t link_iterations = 0;  ///< planner iterations over every planned link
};

/// What link_rapids does with a rapid move the tool cannot make straight.
enum class BlockedRapids {
  kPlan,    ///< replace it by plan_link()'s polyline
  kReject,  ///< no solution, naming the move and the fixture (straight rapids only)
};

/// Checks every cutting move of `toolpath` against `world` and replaces every rapid move that
/// is not free by plan_link()'s polyline (rapid lines; options.straight_first is ignored: the
/// straight line was just found blocked). Dwells keep their place.
///
/// Cutting lines are checked exactly with world.check_radius_m(). Arcs are checked as chords
/// whose sagitta is at most half the clearance (1 um without clearance), so a cutting arc that
/// passes clears every fixture by at least tool radius + clearance / 2 (tool radius - 1 um).
/// Rapid lines (kept or planned) clear by tool radius + clearance (world.is_free).
///
/// Throws std::invalid_argument when a cutting move touches a fixture (the message names the
/// move, its G-code line when it has one, its start point and the fixture), or an end of a
/// blocked rapid lies inside a fixture (plan_link's message). No solution when a rapid is
/// blocked and `blocked` is kReject, or its link is not found within options.max_iterations
/// (the reason names the rapid move).
Expected<LinkedToolpath> link_rapids(const Toolpath& toolpath, const CollisionWorld& world,
                                     const LinkOptions& options = {},
                                     BlockedRapids blocked = BlockedRapids::kPlan);

}  // namespace quell::planner
