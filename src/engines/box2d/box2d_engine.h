#pragma once
// Box2D 2.4.1 behind the Engine interface.
//
// Units: Debian's libbox2d is compiled with metre-sized tolerances (linear slop 5 mm, AABB
// margin 0.1 m; docs/box2d-notes in shared/reference), so the adapter simulates in scaled
// length units (default 1 unit = 1 mm) and converts every quantity at this boundary:
//   length  x_b = x / L          (L = length_unit_m)
//   mass    kg, unchanged: fixture density = rho * rod_length * L^2 (mass per unit area)
//   time    s, unchanged
//   force   F_b = F / L          (kg unit / s^2); impulses likewise
// Friction: Box2D mixes fixture frictions as sqrt(f1 f2); fixtures carry values chosen so
// every pair gets the scene's coefficient, and the contact listener sets the own friction
// of a rigid body's discs (RigidBodySpec::friction) on their contacts, which no mixing can.
// Sleeping and continuous collision are off (both break a tilt test: SetGravity wakes
// nobody; CCD double-counts PostSolve and is 10x slower).
// Rolling resistance, when the material has it, is a friction joint per contact
// (rolling_joints.h).
#include <memory>
#include <string>
#include <vector>

#include <box2d/b2_math.h>

#include "core/engine.h"
#include "engines/box2d/contact_ages.h"
#include "engines/box2d/rolling_joints.h"

class b2World;
class b2Body;
class b2Fixture;

namespace tiltbox {

class JsonReader;

struct Box2DSettings {
  // 0.5 ms: at 1 ms every A1 packing failed 0.5-1.7 deg earlier than at 0.5 ms, where
  // Box2D agrees with the dem engine within 0.4 deg per packing (docs/results.md).
  double time_step_s = 1.0 / 2000.0;
  // 50/20: the cheapest engine setting within 0.5 deg of the converged angle on every case
  // studied (docs/benchmarks.md, mean |error|: A1 0.19, moist A2 0.35, B1 0.14 deg). 20/8 is
  // nearer on A1 and A2 (0.07, 0.01) for half the CPU, so those two scenes ship it, but it
  // reads 0.74 deg low on B1 (seed 1), where it also creeps faster from the start of the tilt.
  int velocity_iterations = 50;
  int position_iterations = 20;
  double length_unit_m = 0.001;

  /// Reads `/engines/box2d` (absent members keep their defaults).
  static Box2DSettings read(JsonReader& block);
  /// Pinned settings of the packing deposition, independent of the run defaults, so that a
  /// change of run settings never changes (or invalidates) the packings.
  static Box2DSettings for_deposition();
  nlohmann::json to_json() const;
};

class Box2DEngine final : public Engine {
 public:
  Box2DEngine(const ContactModel& model, const Box2DSettings& settings);
  ~Box2DEngine() override;

  std::string name() const override { return "box2d"; }
  nlohmann::json settings() const override { return settings_.to_json(); }
  double time_step() const override { return settings_.time_step_s; }

  int add_disc(const DiscSpec& disc) override;
  int add_segment(const SegmentSpec& segment) override;
  int add_rigid_body(const RigidBodySpec& body) override;
  void remove_disc(int id) override;
  void fix_disc(int id) override;
  void remove_segment(int id) override;
  void set_preparation_friction(std::optional<double> mu) override;
  void set_gravity(const Vec2& g) override;
  void set_segment_velocity(int id, const Vec2& velocity) override;
  void set_body_force(int id, const Vec2& force) override;
  void set_body_velocity(int id, std::optional<Vec2> velocity) override;
  void set_adhesion(const AdhesionLaw& law) override { adhesion_ = law; }
  void expect_bond_to_weight(double weights) override { bond_to_weight_ = weights; }
  /// A step too coarse for the scene's bonds (expect_bond_to_weight).
  std::vector<std::string> caveats() const override;

  void step() override;
  std::uint64_t steps_taken() const override { return steps_; }

  std::size_t disc_count() const override { return discs_.size(); }
  void snapshot(DiscSnapshot& out) const override;
  void contacts(std::vector<Contact>& out) const override;
  std::size_t touching_contact_count() const override;
  void save_state(BinaryWriter& out) const override;
  void load_state(BinaryReader& in) override;

  /// Unit conversion at the boundary, public so tests can prove the round trip.
  double to_box2d_length(double metres) const { return metres / settings_.length_unit_m; }
  double from_box2d_length(double units) const { return units * settings_.length_unit_m; }
  double to_box2d_force(double newtons) const { return newtons / settings_.length_unit_m; }
  double from_box2d_force(double units) const { return units * settings_.length_unit_m; }
  double fixture_density() const;

 private:
  struct DiscRecord {
    b2Body* body = nullptr;        ///< dynamic discs own a body; fixed discs share static_body_;
                                   ///< the discs of a rigid body share theirs
    b2Fixture* fixture = nullptr;  ///< null once removed
    b2Vec2 local = b2Vec2(0.0f, 0.0f);  ///< centre in the body's frame (rigid-body members)
    double radius = 0.0;
    double mass = 0.0;
    double own_friction = kNoOwnFriction;  ///< its rigid body's own mu
    bool fixed = false;
  };
  /// The world's one contact listener: tells ages_ when touching begins and ends, and
  /// gives a contact between discs the friction of disc_pair_friction (engine.h).
  class Listener final : public b2ContactListener {
   public:
    explicit Listener(Box2DEngine& engine) : engine_(engine) {}
    void BeginContact(b2Contact* contact) override;
    void EndContact(b2Contact* contact) override;

   private:
    Box2DEngine& engine_;
  };
  struct SegmentRecord {
    b2Fixture* fixture = nullptr;
    double friction = 0.0;
    b2Body* kinematic = nullptr;  ///< own kinematic body once it moves; else on static_body_
  };
  struct BodyForce {
    b2Body* body;
    b2Vec2 force;  ///< Box2D units
  };
  Vec2 centre_of(const DiscRecord& d) const;  ///< metres, box frame
  /// The body of the rigid body that holds disc `id`; throws std::invalid_argument naming
  /// `caller` for a free or fixed disc.
  b2Body* rigid_body_of(int id, const char* caller) const;
  /// Disc `id`'s circle on `body`, centred at `local` in the body's frame (Box2D units);
  /// `dynamic` gives it the rods' density, else none (a fixed disc on static_body_).
  b2Fixture* create_disc_fixture(b2Body* body, int id, double radius, const b2Vec2& local, bool dynamic);
  float disc_fixture_friction() const;
  float segment_fixture_friction(double segment_friction) const;
  void refresh_contact_friction();
  /// Sets a disc-disc contact's friction when one of its discs has its own (Box2D mixed
  /// the fixtures' at the contact's creation); leaves every other contact as mixed.
  void apply_own_friction(b2Contact* contact) const;
  /// Adds the capillary forces of this step: pairs from Box2D's contact list when bridges
  /// need touching discs (range 0), else from a cell search over the discs.
  void apply_adhesion();
  void apply_pair_adhesion(const DiscRecord& a, const DiscRecord& b);

  ContactModel model_;
  Box2DSettings settings_;
  std::unique_ptr<b2World> world_;
  b2Body* static_body_ = nullptr;  ///< carries every fixed disc and wall segment
  std::vector<DiscRecord> discs_;
  std::vector<SegmentRecord> segments_;
  std::optional<double> preparation_friction_;  ///< set while a packing is prepared
  RollingJoints rolling_;
  std::vector<BodyForce> body_forces_;
  AdhesionLaw adhesion_;
  double bond_to_weight_ = 0.0;  ///< expect_bond_to_weight
  std::vector<int> cell_head_, cell_next_;  ///< adhesion cell search (range > 0 only)
  std::vector<Vec2> cell_centre_;           ///< its disc centres, kept to spare an allocation per step
  std::uint64_t steps_ = 0;
  ContactAges ages_{steps_};  ///< when each touching contact began
  bool any_own_friction_ = false;
  Listener listener_{*this};
};

}  // namespace tiltbox
