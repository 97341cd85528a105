// The compression stage (DESIGN §6, paper §6-10): a mass-spring particle system over the
// d-mesh that pushes the marked vertices onto the model boundary without inverting a tet.
#pragma once

// How it works
// ------------
// Springs. An edge spring on every edge (rest length = initial length, damping kd):
//   force on i = -[ks(|dx| - x0) + kd (dv.dx/|dx|)] dx/|dx|,  dx = x_i - x_j, dv = v_i - v_j.
// Altitude (repulsion) springs per tet: vertex p joined to its projection q on the plane of
// the opposite face, h = |p - q|, h0 = initial height:
//   force on p = ks(h0^2/h - h) (p - q)/h, the gradient of the log barrier ks(h^2/2 - h0^2 ln h);
// with reaction_to_face its reaction goes to the face vertices by the barycentric weights
// of q (momentum and angular momentum balanced); otherwise only p feels it (paper form).
// With altitude_springs_per_tet = 3 the spring of the largest initial height is dropped.
//
// Masses (dimensionless): tet mass = (level + 1) / (max_level + 1) (level 0 kept positive);
// particle mass = mean of incident tet masses; no "level" data: every mass is 1.
//
// Labels: mesh.tet_region (>= 1; empty = one label). The surface faces are the faces with
// one tet (label pair (0, label)) and the faces between tets of labels a < b, oriented out of
// the tet labelled b (for one label: the mesh boundary with outward normals).
// Marked vertices move at constant speed `speed * l_i` (l_i = mean initial length of the
// incident edges) along the mean (area weighted) normal n of their incident surface faces,
// when these all have the same label pair (a, b), oriented toward the target: -n when the
// signed distance is > 0 (the vertex lies on the a side of its target surface: outside the
// model for a hull vertex), +n when inside; recomputed every step. A marked vertex with no
// surface face, surface faces of several label pairs (a junction) or a null normal heads
// for its closest target point instead, and arrives when that point is within one step. Only the
// force component perpendicular to that direction acts on them (it integrates a sideways
// velocity). When the trial position crosses the surface (sign change of the signed
// distance) or comes within arrival_tolerance * l_i, the vertex is placed exactly on
// `closest` and fixed; if that placement breaks a tet (below the height floor or inverted)
// it is halted this step and tries again on later steps.
//
// Strain limits, after every trial step: a vertex is halted (old position, zero velocity)
// when an incident tet would get a height below min_height_fraction * its initial height
// (or a non-positive volume), or when it would move more than max_step_fraction * the
// current height (smallest altitude) of an incident tet (not checked for a placement on the
// surface). Halting is a Jacobi fixed point: each round halts every moving vertex of every
// violating tet, then re-checks the tets around the newly halted vertices, until none
// violates; the all-old state is valid, so it terminates, and the result does not depend
// on the thread count. With clamp_steps, a step longer than the step rule allows is first
// shortened to 0.95 * the limit, its velocity scaled alike (strain-rate limiting, as in
// Provot 1995 / Bridson 2002), instead of halting the vertex: a guard against a free vertex
// whose step from rest, dt^2 F/m, exceeds the limit staying halted for ever. Measured on the
// test shapes it changes nothing or costs a little (sphere level 13: 90.5% arrived against
// 91.1% with the paper's halting), so it is off by default.
//
// Stop: when every marked vertex has arrived or has been halted `halt_patience`
// consecutive steps, or after max_steps, or (stall_steps > 0) when the last stall_steps steps
// brought fewer than stall_arrival_fraction * the marked count new arrivals: the last few
// vertices that keep trying can take hundreds of steps over the whole d-mesh (saltdome -l 13:
// 87 arrivals in the last 300 of 359 steps); they are left to the improvement stage's placement.
// (Off by default here, where nothing follows the compression. Measured before the
// improvement stage, stopping early cost angles on one region, the later steps relaxing the
// mesh: cheburashka -e 0.5% 26.0/127.9 -> 25.0/137.4 deg; with the improvement after it, it
// does not, and tetpress stops one region after 10 such steps, several after 20: MeshOptions.)
//
// Boundary queries: the signed distance is 1-Lipschitz, so a marked vertex is queried only
// when the path travelled since its last query could have reached the surface (within the
// tolerance); results are identical to querying every step.
//
// Cost per step: O(edges + tets), parallel with oneTBB: altitude springs per tet (results
// stored per corner), edge springs evaluated at each endpoint (the same bits at both), both
// gathered per vertex over CSR incidences in a fixed order: deterministic for any thread
// count. Memory: about 160 bytes per tet and 8 per edge beside the topology.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "tetpress/geometry.hpp"
#include "tetpress/tet_mesh.hpp"

namespace tetpress {

// The closest point of the model boundary to a query point, and the signed distance to it.
struct BoundaryTarget {
  Vec3 closest;
  double signed_distance = 0.0;  // model units; negative inside the model
  // The target is a curve or point (a junction): the vertex heads straight for `closest`
  // (the sign of signed_distance is then ignored).
  bool point_target = false;
};
// The target surface of mesh vertex `vertex` (a marked vertex) seen from position p: the
// closest point and the signed distance. Must be thread-safe (called concurrently).
using BoundaryQueryFn = std::function<BoundaryTarget(int32_t vertex, const Vec3& p)>;

enum class CompressIntegrator {
  explicit_euler,       // the paper's update of the 6n state: x += dt v(t), v += dt a(t)
  semi_implicit_euler,  // symplectic: v += dt a(t), x += dt v(t + dt)
};

struct CompressParams {
  double ks = 1.5;                   // spring elasticity (force per model length); paper [0.85, 2.3]
  double kd = 0.8;                   // edge spring damping (force per velocity); paper [0.35, 1.3]
  double dt = 0.1;                   // time step (time units; masses are in (0, 1])
  double speed = 0.25;               // marked-vertex speed: fraction of its mean incident edge
                                     // length per unit time (so speed * dt per step)
  double min_height_fraction = 0.4;  // no tet height below this fraction of its initial one
  double max_step_fraction = 0.1;    // no vertex moves more than this fraction of the current
                                     // smallest height of an incident tet in one step
  int max_steps = 3000;              // step cap
  int halt_patience = 20;            // a marked vertex halted this many consecutive steps is stuck
  // Stop when stall_steps steps brought fewer arrivals than stall_arrival_fraction of the
  // marked vertices (0 steps: never; tetpress uses it for several regions, see MeshOptions).
  int stall_steps = 0;
  double stall_arrival_fraction = 0.001;
  double arrival_tolerance = 0.01;   // |signed distance| below this * l_i counts as arrived
  int altitude_springs_per_tet = 4;  // 4 (one per vertex) or 3 (largest initial height dropped)
  bool reaction_to_face = true;      // barycentric reaction on the face; false: one-sided
  bool clamp_steps = false;          // shorten long steps instead of halting (see above);
                                     // false: the paper's halting for the step rule too
  CompressIntegrator integrator = CompressIntegrator::semi_implicit_euler;
  bool record_history = false;  // fill CompressResult::history
  // The altitude springs are computed this many tets at a time into one buffer (memory, not
  // results: any value gives the same bits). Measured on spot -e 0.5% (1.2M tets): peak RSS
  // 350 -> 292 MB against a buffer for every tet, no slower; 2^15 (a 3 MB buffer) against 2^19:
  // the stage's peak 272 -> 224 MB, its seconds the same within the run-to-run noise.
  std::size_t altitude_phase_tets = std::size_t{1} << 15;
};

struct CompressStepStats {
  int arrived = 0;                 // marked vertices on the surface after the step
  int halted = 0;                  // vertices halted during the step
  int marked_halted_by_step = 0;   // marked vertices halted by the step rule
  int marked_halted_by_floor = 0;  // marked vertices halted by the height floor
  int failed_placements = 0;       // of those, surface placements refused
  double min_height_ratio = 1.0;   // min over tets of height / initial height after the step
};

struct CompressResult {
  std::vector<Vec3> positions;         // one per input vertex
  std::vector<uint8_t> arrived;        // 1: marked vertex placed exactly on the surface
  std::vector<uint8_t> halted_at_end;  // 1: marked, not arrived, halted at the last step
  std::vector<uint8_t> on_hull;        // 1: a corner of a face of one tet (the mesh's hull)
  int steps = 0;                       // steps run
  int marked_count = 0;
  int arrived_count = 0;
  int stuck_count = 0;                     // not arrived, halted >= halt_patience consecutive steps
  int moving_count = 0;                    // not arrived, not stuck (the step cap or the stall ended the run)
  bool stalled = false;                    // the stall rule ended the run
  double max_distance_left = 0.0;          // max |signed distance| over non-arrived marked vertices
  double mean_distance_left = 0.0;         // mean of the same (0 when all arrived)
  double min_height_ratio = 1.0;           // min over steps and tets of height / initial height
  std::vector<CompressStepStats> history;  // one per step when params.record_history
};

// Compresses `mesh` (positively oriented tets; int_cell_data "level" optional) so that the
// vertices with marked[i] != 0 land on the boundary. max_level: the level that maps to mass 1
// (>= every tet level). progress(step, arrived, marked, steps_left) is called once per step;
// steps_left estimates the steps still to come: over the marked vertices neither arrived nor
// stuck, the most of (halted: the steps until it is stuck; else: its distance left at its
// speed), at least 1 while any is left.
// Throws InvalidInput on a bad mesh (index out of range, non-positive tet), a `marked` of the
// wrong size, a tet with 4 marked vertices, a level above max_level, or bad parameters.
CompressResult compress_to_boundary(
    const TetMesh& mesh, const std::vector<uint8_t>& marked, int max_level, const BoundaryQueryFn& boundary,
    const CompressParams& params = {},
    const std::function<void(int step, int arrived, int total, int steps_left)>& progress = {});

// Building blocks, exposed for tests.
// Force on x_i from the edge spring (x_i, v_i)-(x_j, v_j) of rest length x0.
Vec3 edge_spring_force(const Vec3& xi, const Vec3& xj, const Vec3& vi, const Vec3& vj, double x0, double ks,
                       double kd);
// Altitude springs of one tet p[0..3] (positive), initial heights h0[k] (0 = no spring):
// forces on the four vertices. With reaction_to_face false only the apexes feel them.
std::array<Vec3, 4> tet_altitude_forces(const std::array<Vec3, 4>& p, const std::array<double, 4>& h0,
                                        double ks, bool reaction_to_face);
// Heights of the four vertices over their opposite faces (signed: negative when inverted).
std::array<double, 4> tet_heights(const std::array<Vec3, 4>& p);

}  // namespace tetpress
