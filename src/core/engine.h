#pragma once
// The interface every physics engine implements. Engine-neutral code (packing, tilt protocol,
// failure detection, analysis, outputs) talks to engines only through it, in SI units in the
// box frame: x along the floor from the toe, y up from the floor. An adapter converts to its
// engine's own units at this boundary and nowhere else.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/adhesion.h"
#include "core/vec.h"

namespace tiltbox {

class BinaryWriter;
class BinaryReader;

/// A disc (one rod seen end on). Fixed discs make rough walls; they never move.
struct DiscSpec {
  Vec2 position = Vec2::Zero();
  double radius = 0.0;
  bool fixed = false;
};

/// A rigid body made of discs (a clump: a nail, a block): its discs keep their relative
/// positions. Engine-neutral code still sees discs; the body's discs get consecutive ids.
struct RigidBodySpec {
  std::vector<DiscSpec> discs;  ///< absolute positions at creation; `fixed` is ignored
  /// mu of its discs' contacts with any other disc (a sheet rougher than the rods);
  /// absent: the model's. Contacts with wall segments keep the wall's friction.
  std::optional<double> friction;
};

/// No friction of its own: the disc rubs with the model's mu (RigidBodySpec::friction).
inline constexpr double kNoOwnFriction = -1.0;

/// mu of a contact between two discs, from each one's own friction (kNoOwnFriction if
/// none) and the model's `between_discs`: a disc with its own friction imposes it; of two
/// such discs the rougher wins. Both engines apply this one rule.
inline double disc_pair_friction(double own_a, double own_b, double between_discs) {
  const double own = std::max(own_a, own_b);
  return own >= 0.0 ? own : between_discs;
}

/// A flat wall segment, fixed in the box frame, with its own friction coefficient.
struct SegmentSpec {
  Vec2 a = Vec2::Zero();
  Vec2 b = Vec2::Zero();
  double friction = 0.0;  ///< tan of the wall friction angle
};

/// What the other side of a contact is.
struct BodyRef {
  enum class Kind : std::uint8_t { Disc, Segment };
  Kind kind = Kind::Disc;
  int index = -1;  ///< disc id or segment id
};

/// One touching contact, forces on `b` from `a` split along the normal `normal` (unit,
/// from a to b) and the tangent (normal rotated by -90 deg), in newtons per rod.
struct Contact {
  int a = -1;          ///< disc id (always a disc)
  BodyRef b;           ///< disc or wall segment
  Vec2 point = Vec2::Zero();
  Vec2 normal = Vec2::Zero();
  Vec2 branch = Vec2::Zero();  ///< centre of a to centre of b (to the contact point for segments)
  double normal_force = 0.0;   ///< compressive > 0
  double tangential_force = 0.0;
  bool sliding = false;        ///< |tangential| at the Coulomb limit
  double rolling_moment = 0.0; ///< N m per rod on a (rolling resistance), 0 without it
  double adhesion_force = 0.0; ///< capillary attraction, N per rod, on top of normal_force
  double age_s = 0.0;          ///< simulated time since the two began touching
};

/// Disc state read back in one call, structure of arrays, indexed by disc id.
struct DiscSnapshot {
  std::vector<Vec2> position;
  std::vector<Vec2> velocity;
  std::vector<double> angular_velocity;
  std::vector<double> radius;
  std::vector<double> mass;          ///< kg per rod
  std::vector<std::uint8_t> active;  ///< 0 once removed
  std::vector<std::uint8_t> fixed;
  std::size_t size() const { return position.size(); }
};

/// Contact law parameters the engine needs, per rod (the scene's material and rod length).
struct ContactModel {
  double rod_length = 0.05;
  double density = 2700.0;
  double friction = 0.0;  ///< mu between discs
  double kn = 0.0, ks = 0.0, eta_n = 0.0, eta_s = 0.0;  ///< per unit rod length
  double restitution = 0.0;
  double rolling_friction = 0.0;  ///< mu_r; the limit moment is mu_r R_eff f_N (Material)
};

class Engine {
 public:
  virtual ~Engine() = default;

  virtual std::string name() const = 0;
  /// Every setting in force (defaults filled in), for result.json and cache keys.
  virtual nlohmann::json settings() const = 0;
  virtual double time_step() const = 0;
  /// Settings the engine accepts but that are known to bias this model's results, one
  /// sentence each saying what was measured and where: result.json lists them and the run
  /// prints them. Empty when nothing in force is known to bias the answer.
  virtual std::vector<std::string> caveats() const { return {}; }
  /// The scene's bond strength in weights of its lightest disc (Scene::bond_to_smallest_weight),
  /// told before the run: an engine whose settings converge more slowly the stronger the
  /// bonds names that in caveats().
  virtual void expect_bond_to_weight(double /*weights*/) {}
  /// Model seconds that stand for one second of the scene's protocol: an engine whose
  /// dynamics it slows on purpose (the dem engine's inertia scaling with
  /// restore_time_scale) asks for the tilt to be slowed alike (TiltSpec::slowed_by).
  virtual double time_dilation() const { return 1.0; }
  /// The smallest radius a free disc or a rigid body's disc may have: an engine whose time
  /// step is chosen for the lightest rod (the dem engine) refuses anything smaller, so
  /// engine-neutral code can say so before building (a sheet thinner than the smallest rod).
  /// 0: any radius.
  virtual double smallest_disc_radius() const { return 0.0; }

  // --- building the model; ids are dense, in insertion order, and never reused
  virtual int add_disc(const DiscSpec& disc) = 0;
  virtual int add_segment(const SegmentSpec& segment) = 0;
  /// Returns the id of the body's first disc; the others follow consecutively.
  virtual int add_rigid_body(const RigidBodySpec& body) = 0;
  virtual void remove_disc(int id) = 0;
  /// Makes a free disc fixed where it stands (it stops and never moves again): the deep
  /// part of a slope that a test does not need to move. Throws std::invalid_argument for
  /// a disc of a rigid body.
  virtual void fix_disc(int id) = 0;
  virtual void remove_segment(int id) = 0;
  /// While a packing is prepared, every contact (discs and walls alike) slides with the one
  /// coefficient `mu` and rolls freely: 0 is the frictionless dense deposition, more leaves
  /// the bed looser (packing.deposition_friction). std::nullopt restores the model's
  /// friction and rolling resistance.
  virtual void set_preparation_friction(std::optional<double> mu) = 0;
  virtual void set_gravity(const Vec2& g) = 0;
  /// Moves a wall segment rigidly at `velocity` (m/s, box frame) from the next step on
  /// (a shear box's upper half); its contacts feel the wall's velocity. Zero stops it.
  virtual void set_segment_velocity(int id, const Vec2& velocity) = 0;
  /// A constant external force (N per rod) on the rigid body that holds disc `id`, applied
  /// at its centre of mass every step until changed (a dead load on a loading plate).
  /// Throws std::invalid_argument if the disc is not part of a rigid body.
  virtual void set_body_force(int id, const Vec2& force) = 0;
  /// Drives the rigid body that holds disc `id` at `velocity` (m/s, box frame), without
  /// turning, from the next step on: it pushes what it meets and nothing pushes it back (a
  /// sheet pressed into the slope). std::nullopt frees it again, a dynamic body at rest.
  /// Throws std::invalid_argument if the disc is not part of a rigid body.
  virtual void set_body_velocity(int id, std::optional<Vec2> velocity) = 0;
  /// Capillary adhesion between discs from the next step on (AdhesionLaw::Model::None:
  /// off, and then it costs nothing).
  virtual void set_adhesion(const AdhesionLaw& law) = 0;

  // --- running
  virtual void step() = 0;
  virtual std::uint64_t steps_taken() const = 0;

  // --- reading back
  virtual std::size_t disc_count() const = 0;  ///< ids issued, removed ones included
  virtual void snapshot(DiscSnapshot& out) const = 0;
  virtual void contacts(std::vector<Contact>& out) const = 0;
  virtual std::size_t touching_contact_count() const = 0;

  // --- checkpoints
  /// Writes the dynamic state: disc and body poses and velocities, contact histories and
  /// ages, the step count. The model itself (discs, walls, removals, fixes, gravity,
  /// adhesion, body forces) is not in it: the caller rebuilds that by the same calls.
  virtual void save_state(BinaryWriter& out) const = 0;
  /// Restores what save_state wrote onto an engine freshly built by the same calls. A
  /// run continues from it the same way whichever process built the engine: the
  /// checkpointing run itself continues on such a rebuilt engine (tilt_test.h).
  /// Throws InputError (through the reader) when the state does not fit the model.
  virtual void load_state(BinaryReader& in) = 0;
};

}  // namespace tiltbox
