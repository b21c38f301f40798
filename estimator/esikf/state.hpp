#pragma once
// The ESIKF's manifold: the navigation state of core/state.hpp with its 26-dimensional error
// state, boxplus/boxminus and the Jacobian of boxminus the iterated update needs.
//
// Error-state layout (indices into a 26-vector), as in the paper and then the map offset:
//   [0,3) rotation (right perturbation: R (+) d = R Exp(d))   [3,6) position   [6,9) velocity
//   [9,12) gyro bias   [12,15) accel bias   [15,17) gravity on S2   [17] inverse exposure
//   [18,22) receiver clock bias per ClockSystem, m   [22] receiver clock drift, m/s
//   [23,26) map offset (NavState::map_offset), m
#include <Eigen/Core>

#include "core/state.hpp"

namespace livgo::esikf {

namespace idx {
constexpr int rot = 0;
constexpr int pos = 3;
constexpr int vel = 6;
constexpr int gyro_bias = 9;
constexpr int accel_bias = 12;
constexpr int gravity = 15;  // 2 columns
constexpr int exposure = 17;
constexpr int clock = 18;  // kNumClockSystems columns
constexpr int drift = 22;
constexpr int map_offset = 23;
constexpr int dim = 26;
}  // namespace idx
static_assert(idx::clock + kNumClockSystems == idx::drift, "clock block layout");
static_assert(idx::drift + 1 == idx::map_offset && idx::map_offset + 3 == idx::dim, "layout");
static_assert(idx::dim == NavState::kErrorDim, "error-state dimension");

using State = NavState;
using ErrorVector = Eigen::Matrix<double, idx::dim, 1>;
using Covariance = Eigen::Matrix<double, idx::dim, idx::dim>;

// Quantities outside the state whose errors are correlated with it, held as Schmidt "consider"
// parameters: updates use their uncertainty but never change their value or covariance, only
// the cross-covariance. The TDCP anchor is one: a copy of the antenna position and clocks at
// the previous epoch, which the state has moved on from but is still correlated with.
struct ConsiderBlock {
  Eigen::Matrix<double, idx::dim, Eigen::Dynamic> cross;  // cov(state error, consider error)
  Eigen::MatrixXd covariance;                             // of the consider errors
  int size() const { return static_cast<int>(covariance.rows()); }
};

// Orthonormal basis (3x2) of the tangent plane of S2 at g. Deterministic in g, so that the
// gravity error of two states with the same gravity is expressed in the same basis.
Eigen::Matrix<double, 3, 2> s2_basis(const Eigen::Vector3d& g);
// g (+) d = Exp(B(g) d) g: rotates g by the angle |d| (rad), keeping its norm.
Eigen::Vector3d s2_boxplus(const Eigen::Vector3d& g, const Eigen::Vector2d& d);
// a (-) b: the d with b (+) d = a (for a, b of equal norm).
Eigen::Vector2d s2_boxminus(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

State boxplus(const State& x, const ErrorVector& d);
// a (-) b, so that boxplus(b, boxminus(a, b)) == a.
ErrorVector boxminus(const State& a, const State& b);

// d/dd [(x (+) d) (-) x0] at d = 0: identity except the rotation block (Jr^-1 of
// Log(R0^T R)) and the gravity block. The iterated update moves the prior covariance to the
// current iterate with it.
Covariance boxminus_jacobian(const State& x, const State& x0);

// Covariance of the position as the LiDAR map sees it: of p - map_offset once the offset is a
// state; before, the offset is a constant (its prior variance only keeps P invertible for the
// information form), so the position's own block.
Eigen::Matrix3d map_relative_position_covariance(const Covariance& P, bool map_offset_is_state);

// The map laid down at a pose the LiDAR cannot hold along a direction u carries that pose's
// error along u: the points are placed at p - m, so their offset from G is the state's offset
// plus the position error (dm_new = dp along u). `weak` (3x3, a projector onto the weak
// directions in G, symmetric) applies dm' = (I - weak) dm + weak dp to the covariance and to
// the consider block's cross-covariance (`cross` may be null). Nothing else changes: no
// mean moves, and where weak is 0 the covariance stays as it was.
void tie_map_offset_to_position(Covariance& P, const Eigen::Matrix3d& weak,
                                Eigen::Matrix<double, idx::dim, Eigen::Dynamic>* cross);
// The same as the error-state transition T (P' = T P T^T): the identity but for the map
// offset's rows. A smoother takes it as part of the transition to the next node: the tie is a
// change of the offset from then on, not a fact about the offset before it.
Covariance map_offset_tie_transition(const Eigen::Matrix3d& weak);

// True when every field is finite and R is a rotation (within 1e-6).
bool is_valid(const State& x);

}  // namespace livgo::esikf
