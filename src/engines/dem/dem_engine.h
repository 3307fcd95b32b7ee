#pragma once
// The paper's own distinct element model behind the Engine interface: discs with three
// degrees of freedom, incremental spring-dashpot-Coulomb contacts with history
// (contact_law.h), explicit central-difference integration, SI units throughout.
//
// Speed: structure of arrays; a Verlet list with a skin, rebuilt only when a disc has moved
// half the skin (contact history carried across rebuilds); OpenMP over contacts, then over
// runs of them for the force sums, each disc adding its contacts in pair order, so results
// depend neither on the thread count nor on the skin; no allocation in the step between
// rebuilds.
#include <optional>
#include <vector>

#include "core/engine.h"
#include "engines/dem/contact_law.h"

namespace tiltbox {

class JsonReader;

struct DemSettings {
  static constexpr std::size_t kParallelFrom = 10000;  ///< discs from which threads=0 means all

  double time_step_fraction = 0.2;     ///< of the critical time step
  std::optional<double> time_step_s;   ///< explicit step instead of the fraction
  bool allow_unstable_time_step = false;  ///< accept a step above critical (stability tests only)
  double stiffness_scale = 1.0;        ///< k_N, k_S times this; dashpots times sqrt(this) (same damping ratio)
  /// Inertia scaling: every mass and moment of inertia times this in the equations of
  /// motion, the forces (weight included) unchanged. Statics are untouched; dynamics slow
  /// by sqrt(this); the paper's overdamped contacts let the critical step grow almost as
  /// this (docs/dem-engine.md). 1 = the paper.
  double inertia_scale = 1.0;
  /// With inertia scaling, slow the protocol by sqrt(inertia_scale) as well (tilt rate
  /// divided, settling and hold times multiplied): the scaled equations are then the
  /// paper's in a time sqrt(S) slower, with every dashpot divided by sqrt(S), and the tilt
  /// sees the unscaled model's time scale. Without it a scaled slope reads late, as under
  /// a faster tilt (docs/dem-engine.md, settings S100 against S100eq).
  bool restore_time_scale = false;
  /// Inertia scaling with rolling resistance is refused (it read 1.62 deg low on A1
  /// rods-calibrated, with the time scale restored): a scene that ships the scaling for the
  /// paper's material must not turn a calibrated run biased unnoticed. This runs it anyway,
  /// for studies of the bias; the run then lists it under caveats.
  bool allow_biased_inertia_scaling = false;
  /// eta_R, the rolling dashpot as a fraction of the rolling mode's critical damping (Ai et
  /// al. 2011; contact_law.h). Acts only with rolling resistance. 0.3 damps the rolling
  /// spring's ringing yet leaves the limit torque, not the dashpot, to resist a rolling
  /// disc (0 is LIGGGHTS' "epsd2", no dashpot; docs/dem-engine.md).
  double rolling_damping_ratio = 0.3;
  double skin_fraction = 0.25;         ///< Verlet skin, fraction of the smallest disc diameter
  /// 0 = all of OpenMP's threads once the model holds kParallelFrom discs, one below:
  /// a small model's step is too short to pay for a thread team (A1's 2,679 discs ran
  /// 1.6 times slower on two threads than on one; docs/dem-engine.md), and idle teams of
  /// two runs on one machine spin against each other.
  int threads = 0;

  static DemSettings read(JsonReader& block);
  nlohmann::json to_json() const;
};

class DemEngine final : public Engine {
 public:
  /// `smallest_radius` is the lightest disc the model will hold: it fixes the time step.
  /// A step above critical throws std::invalid_argument unless allowed by the settings.
  DemEngine(const ContactModel& model, const DemSettings& settings, double smallest_radius);

  std::string name() const override { return "dem"; }
  nlohmann::json settings() const override;
  double time_step() const override { return dt_; }
  /// Inertia scaling with rolling resistance, and softened contacts under strong bonds
  /// (expect_bond_to_weight), each with what was measured.
  std::vector<std::string> caveats() const override;
  void expect_bond_to_weight(double weights) override { bond_to_weight_ = weights; }
  double time_dilation() const override;
  double critical_time_step() const { return dt_critical_; }
  double smallest_disc_radius() const override { return smallest_radius_; }
  const dem::ContactLaw& law() const { return law_; }

  int add_disc(const DiscSpec& disc) override;
  int add_segment(const SegmentSpec& segment) override;
  int add_rigid_body(const RigidBodySpec& body) override;
  void remove_disc(int id) override;
  void fix_disc(int id) override;
  void remove_segment(int id) override;
  void set_preparation_friction(std::optional<double> mu) override;
  void set_gravity(const Vec2& g) override { gravity_accel_ = g / settings_.inertia_scale; }
  void set_segment_velocity(int id, const Vec2& velocity) override;
  void set_body_force(int id, const Vec2& force) override;
  void set_body_velocity(int id, std::optional<Vec2> velocity) override;
  void set_adhesion(const AdhesionLaw& law) override;

  void step() override;
  std::uint64_t steps_taken() const override { return steps_; }

  std::size_t disc_count() const override { return x_.size(); }
  void snapshot(DiscSnapshot& out) const override;
  void contacts(std::vector<Contact>& out) const override;
  std::size_t touching_contact_count() const override;
  void save_state(BinaryWriter& out) const override;
  void load_state(BinaryReader& in) override;

  /// Sets a disc's velocity (tests: collisions with a known approach speed).
  void set_velocity(int id, const Vec2& v, double omega = 0.0);
  std::size_t neighbour_list_builds() const { return builds_; }

 private:
  // A candidate pair from the Verlet list, with its contact history.
  struct Pair {
    int i = -1, j = -1;  ///< j = segment id for wall pairs
    dem::SpringState spring;
    dem::ContactForce force;  ///< zero while apart (the sums add it unconditionally)
    Vec2 normal = Vec2::Zero();  ///< unit, from i to j (or to the wall)
    double adhesion = 0.0;       ///< capillary attraction (disc pairs), also across a small gap
    bool touching = false;
    std::uint64_t born_step = 0;  ///< step count when this contact began (its age)
  };
  // A clump: its discs' contact forces are summed into one force and torque about the
  // centre of mass, the body is integrated, and its discs are placed from its pose.
  struct Body {
    int first = 0, count = 0;   ///< its disc ids
    Vec2 x = Vec2::Zero(), v = Vec2::Zero();
    double angle = 0.0, omega = 0.0;
    double inv_mass = 0.0, inv_inertia = 0.0;
    Vec2 external_force = Vec2::Zero();
    std::optional<Vec2> driven;  ///< set: moves at this velocity whatever the forces (kinematic)
    std::vector<Vec2> offset;   ///< disc centres relative to x at angle 0
  };
  struct Segment {
    Vec2 a, b;
    double friction;
    bool active = true;
    Vec2 velocity = Vec2::Zero();
  };

  dem::ContactLaw law_for_wall(const Segment& s) const;
  /// The rigid body that holds disc `id`; throws std::invalid_argument naming `caller` for a
  /// disc of no body.
  Body& rigid_body_of(int id, const char* caller);
  double mu_between_discs() const { return preparation_friction_.value_or(model_.friction); }
  void rebuild_neighbour_list();
  /// Copies the history of every pair of `old` that is still in `pairs`.
  static void carry_history(std::vector<Pair>& pairs, const std::vector<Pair>& old);
  void compute_disc_pairs();
  void compute_wall_pairs();
  void cut_pairs_into_runs();  ///< the threads' runs for sum_contact_forces, at each build
  void sum_contact_forces();   ///< over the pairs in order, threads on runs of them
  void integrate_discs();
  void integrate_bodies();
  void move_segments();
  /// The team for the step loops: the settings' count, or the default rule above.
  int resolve_team_size() const;

  ContactModel model_;
  DemSettings settings_;
  dem::ContactLaw law_;
  double dt_ = 0.0, dt_critical_ = 0.0;
  double smallest_radius_ = 0.0;
  double skin_ = 0.0;
  AdhesionLaw adhesion_;
  double bond_to_weight_ = 0.0;  ///< expect_bond_to_weight
  double list_reach_ = 0.0;  ///< gap up to which pairs enter the Verlet list: skin + adhesion range
  Vec2 gravity_accel_ = Vec2::Zero();  ///< g / inertia_scale: the weight's acceleration of a scaled mass
  std::optional<double> preparation_friction_;  ///< set while a packing is prepared
  bool rebuild_pending_ = true;
  double max_drift2_ = 0.0;  ///< largest squared move since the last build, from the integration
  double wall_drift_ = 0.0;  ///< farthest a moving segment went since the last build
  bool any_moving_segment_ = false;
  std::uint64_t steps_ = 0;
  std::size_t builds_ = 0;
  int team_ = 1;  ///< threads in the step loops, fixed at each neighbour-list build

  // Discs, structure of arrays, by id.
  std::vector<Vec2> x_, v_, force_;
  std::vector<double> phi_dot_, torque_, r_, mass_;
  std::vector<double> inv_mass_, inv_inertia_;  ///< of the scaled inertia (DemSettings::inertia_scale)
  std::vector<std::uint8_t> active_, fixed_;
  /// Added since the last step: its overlaps are a given assembly's, not an impact.
  std::vector<std::uint8_t> fresh_;
  bool any_fresh_ = false;  ///< whether fresh_ has a flag to clear
  std::vector<Vec2> x_at_build_;
  std::vector<Segment> segments_;
  std::vector<Body> bodies_;
  std::vector<int> body_of_;  ///< per disc: its rigid body, or -1
  std::vector<double> own_friction_;  ///< per disc: its body's own mu, or kNoOwnFriction
  bool any_own_friction_ = false;

  // Verlet lists, sorted by (i, j): the merge that carries history relies on it, and so
  // does the fixed order of the force sums. Thread t sums the pairs [run_begin_[t],
  // run_begin_[t + 1]) into the discs below run_disc_end_[t]; crossing_pairs_ are those
  // whose j lies beyond (their sides j are added first).
  std::vector<Pair> disc_pairs_, wall_pairs_, old_pairs_;
  std::vector<std::size_t> run_begin_;
  std::vector<int> run_disc_end_;
  std::vector<std::size_t> crossing_pairs_;
  std::vector<int> cell_head_, cell_next_;
};

}  // namespace tiltbox
