#include "engines/box2d/box2d_engine.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>
#include <vector>
#include <stdexcept>
#include <string>

#include "core/binary_io.h"
#include "core/json_reader.h"

namespace tiltbox {
namespace {

// Fixture user data: disc ids as is, segment ids offset so the two never collide.
constexpr std::uintptr_t kSegmentTag = std::uintptr_t(1) << 40;

std::uintptr_t disc_tag(int id) { return static_cast<std::uintptr_t>(id) + 1; }
std::uintptr_t segment_tag(int id) { return kSegmentTag + static_cast<std::uintptr_t>(id); }

BodyRef decode(const b2Fixture* f) {
  // b2Fixture::GetUserData has no const overload in 2.4.1; it only reads here.
  const std::uintptr_t tag = const_cast<b2Fixture*>(f)->GetUserData().pointer;
  if (tag >= kSegmentTag) return {BodyRef::Kind::Segment, static_cast<int>(tag - kSegmentTag)};
  return {BodyRef::Kind::Disc, static_cast<int>(tag) - 1};
}

// b2World keeps the inverse of the previous step in a private member and scales the
// warm-starting impulses by dt / dt_previous. A world rebuilt from a checkpoint has no
// previous step, so it would start cold; this reaches the member through the one route
// C++ leaves to private members (an explicit instantiation may name them). If Box2D
// renames it, this stops compiling rather than misbehaving.
struct WorldInvDt0 {
  using type = float b2World::*;
  friend type member(WorldInvDt0);
};
template <typename Tag, typename Tag::type M>
struct PrivateMember {
  friend typename Tag::type member(Tag) { return M; }
};
template struct PrivateMember<WorldInvDt0, &b2World::m_inv_dt0>;

// Above kStrongBondWeights (core/adhesion.h) Box2D's angle depends on its step well below the
// 0.5 ms default, which was chosen on A1, A2 (7.7 weights: 0.35 deg from its reference) and
// B1. At B2's 25 every halving down to 0.0625 ms raised the angle (docs/benchmarks.md, study
// mini-B2-P0.0667-box2d; docs/results-session23.md), and bridges spanning 0.01 mm gaps made
// the first halving's rise larger, not smaller (docs/results-session24.md). At 0.5 ms the
// iterations fall short there as well: 100/40 read 4 deg higher than 50/20, while at 0.25 ms
// they added 0.36 deg (docs/results-session32.md).
// The strongest bond whose step dependence has been measured (B2 at 0.0667 N per rod).
constexpr double kMeasuredBondWeights = 25.1;

}  // namespace

Box2DSettings Box2DSettings::read(JsonReader& r) {
  Box2DSettings s;
  s.time_step_s = r.number_or("time_step_s", s.time_step_s, Range::open_closed(0.0, 0.1));
  s.velocity_iterations = static_cast<int>(r.integer_or("velocity_iterations", s.velocity_iterations, 1, 1000));
  s.position_iterations = static_cast<int>(r.integer_or("position_iterations", s.position_iterations, 0, 1000));
  s.length_unit_m = r.number_or("length_unit_m", s.length_unit_m, Range::closed(1e-6, 1.0));
  r.finish();
  return s;
}

Box2DSettings Box2DSettings::for_deposition() {
  Box2DSettings s;
  s.time_step_s = 1.0 / 1000.0;
  s.velocity_iterations = 50;
  s.position_iterations = 20;
  s.length_unit_m = 0.001;
  return s;
}

nlohmann::json Box2DSettings::to_json() const {
  return {{"time_step_s", time_step_s},
          {"velocity_iterations", velocity_iterations},
          {"position_iterations", position_iterations},
          {"length_unit_m", length_unit_m}};
}

Box2DEngine::Box2DEngine(const ContactModel& model, const Box2DSettings& settings)
    : model_(model), settings_(settings), world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  world_->SetAllowSleeping(false);
  world_->SetContinuousPhysics(false);
  world_->SetWarmStarting(true);
  world_->SetContactListener(&listener_);
  b2BodyDef def;
  def.type = b2_staticBody;
  static_body_ = world_->CreateBody(&def);
}

std::vector<std::string> Box2DEngine::caveats() const {
  if (bond_to_weight_ <= kStrongBondWeights) return {};
  const long weights = std::lround(bond_to_weight_);
  std::ostringstream text;
  text << "bonds of " << weights << " weights of the lightest disc (above " << kStrongBondWeights
       << ") at time_step_s " << settings_.time_step_s * 1000.0
       << " ms: Box2D's angle rises as its step falls there. With bonds of 25 weights B2 read 1.00 deg higher at "
          "0.25 ms than at 0.5 ms, and a B2 at 0.31 scale, whose strength is mostly its bonds, read 52.18, 55.24, "
          "56.04 and 56.86 deg at 0.5, 0.25, 0.125 and 0.0625 ms with touching bonds, still rising "
          "(docs/benchmarks.md, study mini-B2-P0.0667-box2d); with bridges across gaps of 0.01 mm it read 52.58, "
          "58.04, 60.17 and 59.93 deg at 0.5, 0.25, 0.125 and 0.0625 ms, within 0.5 deg of converged only from "
          "0.125 ms (study mini-B2-P0.0667-rup0.01mm-box2d), and with more iterations it read 56.56 and 57.28 "
          "deg at 0.5 ms (100/40, 200/80) and 0.36 deg more at 0.25 ms (100/40): at the default step the "
          "iterations fall short too";
  if (bond_to_weight_ > kMeasuredBondWeights) text << "; " << weights << " weights is beyond the 25 measured";
  text << ". Measure the step and the iterations on the case: tools/bench-accuracy SCENE --settings \"default "
          "dt025 dt0125 dtref it100 engref\"";
  return {text.str()};
}

Box2DEngine::~Box2DEngine() {
  world_->SetContactListener(nullptr);  // listener_ and ages_ go before world_
}

double Box2DEngine::fixture_density() const {
  const double L = settings_.length_unit_m;
  return model_.density * model_.rod_length * L * L;
}

float Box2DEngine::disc_fixture_friction() const {
  return static_cast<float>(preparation_friction_.value_or(model_.friction));
}

float Box2DEngine::segment_fixture_friction(double segment_friction) const {
  // Box2D mixes sqrt(f_disc * f_segment): that must equal the segment's friction, or the
  // preparation coefficient (then both fixtures carry it).
  if (preparation_friction_) return static_cast<float>(*preparation_friction_);
  if (model_.friction <= 0.0) return 0.0f;
  return static_cast<float>(segment_friction * segment_friction / model_.friction);
}

int Box2DEngine::add_disc(const DiscSpec& disc) {
  if (!(disc.radius > 0.0) || !std::isfinite(disc.position.x()) || !std::isfinite(disc.position.y())) {
    throw std::invalid_argument("Box2DEngine::add_disc: radius must be > 0 and the position finite");
  }
  const int id = static_cast<int>(discs_.size());
  DiscRecord rec;
  rec.radius = disc.radius;
  rec.fixed = disc.fixed;
  rec.mass = disc.fixed ? 0.0 : model_.density * kPi * disc.radius * disc.radius * model_.rod_length;

  const b2Vec2 p(static_cast<float>(to_box2d_length(disc.position.x())),
                 static_cast<float>(to_box2d_length(disc.position.y())));
  if (disc.fixed) {
    rec.body = static_body_;
    rec.fixture = create_disc_fixture(static_body_, id, disc.radius, p, false);
  } else {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = p;
    rec.body = world_->CreateBody(&bd);
    rec.fixture = create_disc_fixture(rec.body, id, disc.radius, b2Vec2(0.0f, 0.0f), true);
  }
  discs_.push_back(rec);
  return id;
}

b2Fixture* Box2DEngine::create_disc_fixture(b2Body* body, int id, double radius, const b2Vec2& local, bool dynamic) {
  b2CircleShape circle;
  circle.m_radius = static_cast<float>(to_box2d_length(radius));
  circle.m_p = local;
  b2FixtureDef fd;
  fd.shape = &circle;
  fd.friction = disc_fixture_friction();
  fd.restitution = static_cast<float>(model_.restitution);
  fd.density = dynamic ? static_cast<float>(fixture_density()) : 0.0f;
  fd.userData.pointer = disc_tag(id);
  return body->CreateFixture(&fd);
}

int Box2DEngine::add_rigid_body(const RigidBodySpec& spec) {
  if (spec.discs.empty()) throw std::invalid_argument("Box2DEngine::add_rigid_body: no discs");
  Vec2 origin = Vec2::Zero();
  for (const auto& d : spec.discs) origin += d.position;
  origin /= static_cast<double>(spec.discs.size());
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.position.Set(static_cast<float>(to_box2d_length(origin.x())), static_cast<float>(to_box2d_length(origin.y())));
  if (spec.friction && !(*spec.friction >= 0.0)) {
    throw std::invalid_argument("Box2DEngine::add_rigid_body: friction must be >= 0");
  }
  b2Body* body = world_->CreateBody(&bd);
  const int first = static_cast<int>(discs_.size());
  for (const auto& d : spec.discs) {
    if (!(d.radius > 0.0)) throw std::invalid_argument("Box2DEngine::add_rigid_body: radius must be > 0");
    const int id = static_cast<int>(discs_.size());
    const b2Vec2 local(static_cast<float>(to_box2d_length(d.position.x() - origin.x())),
                       static_cast<float>(to_box2d_length(d.position.y() - origin.y())));
    DiscRecord rec;
    rec.body = body;
    rec.fixture = create_disc_fixture(body, id, d.radius, local, true);
    rec.local = local;
    rec.radius = d.radius;
    rec.mass = model_.density * kPi * d.radius * d.radius * model_.rod_length;
    rec.own_friction = spec.friction.value_or(kNoOwnFriction);
    discs_.push_back(rec);
  }
  if (spec.friction) any_own_friction_ = true;
  return first;
}

int Box2DEngine::add_segment(const SegmentSpec& segment) {
  const int id = static_cast<int>(segments_.size());
  b2EdgeShape edge;
  edge.SetTwoSided(b2Vec2(static_cast<float>(to_box2d_length(segment.a.x())),
                          static_cast<float>(to_box2d_length(segment.a.y()))),
                   b2Vec2(static_cast<float>(to_box2d_length(segment.b.x())),
                          static_cast<float>(to_box2d_length(segment.b.y()))));
  b2FixtureDef fd;
  fd.shape = &edge;
  fd.friction = segment_fixture_friction(segment.friction);
  fd.restitution = static_cast<float>(model_.restitution);
  fd.userData.pointer = segment_tag(id);
  segments_.push_back({static_body_->CreateFixture(&fd), segment.friction});
  return id;
}

void Box2DEngine::remove_disc(int id) {
  DiscRecord& rec = discs_.at(static_cast<std::size_t>(id));
  if (!rec.fixture) return;
  rolling_.forget_fixture(*world_, rec.fixture);
  if (rec.fixed) {
    static_body_->DestroyFixture(rec.fixture);
  } else if (rec.body->GetFixtureList()->GetNext() != nullptr) {  // a rigid body keeps its other discs
    rec.body->DestroyFixture(rec.fixture);
  } else {
    std::erase_if(body_forces_, [&](const BodyForce& bf) { return bf.body == rec.body; });
    world_->DestroyBody(rec.body);
  }
  rec.fixture = nullptr;
  rec.body = nullptr;
}

void Box2DEngine::fix_disc(int id) {
  DiscRecord& rec = discs_.at(static_cast<std::size_t>(id));
  if (!rec.fixture || rec.fixed) return;
  if (rec.body->GetFixtureList()->GetNext() != nullptr) {
    throw std::invalid_argument("Box2DEngine::fix_disc: disc " + std::to_string(id) + " belongs to a rigid body");
  }
  // Fixed discs live on the one static body: move the disc's circle there where it stands.
  const b2Vec2 where = rec.body->GetPosition();
  rolling_.forget_fixture(*world_, rec.fixture);
  std::erase_if(body_forces_, [&](const BodyForce& bf) { return bf.body == rec.body; });
  world_->DestroyBody(rec.body);
  rec.body = static_body_;
  rec.fixture = create_disc_fixture(static_body_, id, rec.radius, where, false);
  rec.fixed = true;
  rec.mass = 0.0;
}

void Box2DEngine::remove_segment(int id) {
  SegmentRecord& rec = segments_.at(static_cast<std::size_t>(id));
  if (!rec.fixture) return;
  rolling_.forget_fixture(*world_, rec.fixture);
  if (rec.kinematic) {
    world_->DestroyBody(rec.kinematic);
    rec.kinematic = nullptr;
  } else {
    static_body_->DestroyFixture(rec.fixture);
  }
  rec.fixture = nullptr;
}

void Box2DEngine::set_preparation_friction(std::optional<double> mu) {
  preparation_friction_ = mu;
  for (auto& d : discs_) {
    if (d.fixture) d.fixture->SetFriction(disc_fixture_friction());
  }
  for (auto& s : segments_) {
    if (s.fixture) s.fixture->SetFriction(segment_fixture_friction(s.friction));
  }
  refresh_contact_friction();
  if (preparation_friction_) rolling_.clear(*world_);
}

void Box2DEngine::set_segment_velocity(int id, const Vec2& velocity) {
  SegmentRecord& rec = segments_.at(static_cast<std::size_t>(id));
  if (!rec.fixture) return;
  if (!rec.kinematic) {  // move the edge from the static body onto a kinematic one of its own
    b2BodyDef bd;
    bd.type = b2_kinematicBody;
    rec.kinematic = world_->CreateBody(&bd);
    b2EdgeShape edge = *static_cast<const b2EdgeShape*>(rec.fixture->GetShape());
    b2FixtureDef fd;
    fd.shape = &edge;
    fd.friction = rec.fixture->GetFriction();
    fd.restitution = rec.fixture->GetRestitution();
    fd.userData.pointer = rec.fixture->GetUserData().pointer;
    rolling_.forget_fixture(*world_, rec.fixture);
    static_body_->DestroyFixture(rec.fixture);
    rec.fixture = rec.kinematic->CreateFixture(&fd);
  }
  rec.kinematic->SetLinearVelocity(b2Vec2(static_cast<float>(to_box2d_length(velocity.x())),
                                          static_cast<float>(to_box2d_length(velocity.y()))));
}

b2Body* Box2DEngine::rigid_body_of(int id, const char* caller) const {
  const DiscRecord& rec = discs_.at(static_cast<std::size_t>(id));
  if (rec.fixed || !rec.body || rec.body->GetFixtureList()->GetNext() == nullptr) {
    throw std::invalid_argument(std::string("Box2DEngine::") + caller + ": disc " + std::to_string(id) +
                                " is not in a rigid body");
  }
  return rec.body;
}

void Box2DEngine::set_body_force(int id, const Vec2& force) {
  b2Body* body = rigid_body_of(id, "set_body_force");
  const b2Vec2 f(static_cast<float>(to_box2d_force(force.x())), static_cast<float>(to_box2d_force(force.y())));
  for (BodyForce& bf : body_forces_) {
    if (bf.body == body) {
      bf.force = f;
      return;
    }
  }
  body_forces_.push_back({body, f});
}

void Box2DEngine::set_body_velocity(int id, std::optional<Vec2> velocity) {
  b2Body* body = rigid_body_of(id, "set_body_velocity");
  // SetType rebuilds the body's contacts (the listener gives them their friction again) and,
  // back to dynamic, its mass from the fixtures' density.
  body->SetType(velocity ? b2_kinematicBody : b2_dynamicBody);
  const Vec2 v = velocity.value_or(Vec2::Zero());
  body->SetLinearVelocity(b2Vec2(static_cast<float>(to_box2d_length(v.x())), static_cast<float>(to_box2d_length(v.y()))));
  body->SetAngularVelocity(0.0f);
}

void Box2DEngine::apply_pair_adhesion(const DiscRecord& a, const DiscRecord& b) {
  if (a.fixed && b.fixed) return;
  const Vec2 ca = centre_of(a), cb = centre_of(b);
  const Vec2 d = cb - ca;
  const double dist = d.norm();
  if (dist == 0.0) return;
  const double f = adhesion_.force(dist - a.radius - b.radius, a.radius, b.radius);
  if (f == 0.0) return;
  const Vec2 on_a = (f / dist) * d;  // towards b, along the centre line, at the centres: no moment on a disc
  const b2Vec2 fa(static_cast<float>(to_box2d_force(on_a.x())), static_cast<float>(to_box2d_force(on_a.y())));
  const b2Vec2 pa(static_cast<float>(to_box2d_length(ca.x())), static_cast<float>(to_box2d_length(ca.y())));
  const b2Vec2 pb(static_cast<float>(to_box2d_length(cb.x())), static_cast<float>(to_box2d_length(cb.y())));
  if (!a.fixed) a.body->ApplyForce(fa, pa, true);
  if (!b.fixed) b.body->ApplyForce(-fa, pb, true);
}

void Box2DEngine::apply_adhesion() {
  if (adhesion_.range() <= 0.0) {
    // Touching discs always have a contact (their AABBs overlap).
    for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
      if (!c->IsTouching()) continue;
      const BodyRef ra = decode(c->GetFixtureA()), rb = decode(c->GetFixtureB());
      if (ra.kind != BodyRef::Kind::Disc || rb.kind != BodyRef::Kind::Disc) continue;
      apply_pair_adhesion(discs_[static_cast<std::size_t>(ra.index)], discs_[static_cast<std::size_t>(rb.index)]);
    }
    return;
  }
  // Bridges across gaps: Box2D keeps contacts only for AABBs within its 0.1-unit margin,
  // so search a cell grid of the largest interaction reach.
  double r_max = 0.0;
  Vec2 lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  std::vector<Vec2>& centre = cell_centre_;
  centre.resize(discs_.size());
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    if (!discs_[i].fixture) continue;
    centre[i] = centre_of(discs_[i]);
    r_max = std::max(r_max, discs_[i].radius);
    lo = lo.cwiseMin(centre[i]);
    hi = hi.cwiseMax(centre[i]);
  }
  if (r_max == 0.0) return;
  const double cell = 2.0 * r_max + adhesion_.range();
  const int nx = static_cast<int>((hi.x() - lo.x()) / cell) + 1, ny = static_cast<int>((hi.y() - lo.y()) / cell) + 1;
  cell_head_.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), -1);
  cell_next_.assign(discs_.size(), -1);
  auto cell_of = [&](const Vec2& p) {
    return std::pair{static_cast<int>((p.x() - lo.x()) / cell), static_cast<int>((p.y() - lo.y()) / cell)};
  };
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    if (!discs_[i].fixture) continue;
    const auto [cx, cy] = cell_of(centre[i]);
    int& head = cell_head_[static_cast<std::size_t>(cy * nx + cx)];
    cell_next_[i] = head;
    head = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    if (!discs_[i].fixture) continue;
    const auto [cx, cy] = cell_of(centre[i]);
    for (int y = std::max(0, cy - 1); y <= std::min(ny - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(nx - 1, cx + 1); ++x) {
        for (int j = cell_head_[static_cast<std::size_t>(y * nx + x)]; j >= 0; j = cell_next_[static_cast<std::size_t>(j)]) {
          if (static_cast<std::size_t>(j) <= i) continue;  // each pair once
          const DiscRecord& a = discs_[i];
          const DiscRecord& b = discs_[static_cast<std::size_t>(j)];
          if (a.body == b.body && !a.fixed) continue;  // members of one rigid body
          apply_pair_adhesion(a, b);
        }
      }
    }
  }
}

void Box2DEngine::refresh_contact_friction() {
  // Existing contacts keep the friction mixed at their creation (box2d-notes pitfall 2).
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    c->ResetFriction();
    apply_own_friction(c);
  }
}

void Box2DEngine::apply_own_friction(b2Contact* contact) const {
  if (!any_own_friction_ || preparation_friction_) return;  // a packing's preparation: all alike
  const BodyRef a = decode(contact->GetFixtureA()), b = decode(contact->GetFixtureB());
  if (a.kind != BodyRef::Kind::Disc || b.kind != BodyRef::Kind::Disc) return;  // walls: mixed as before
  const double own_a = discs_[static_cast<std::size_t>(a.index)].own_friction;
  const double own_b = discs_[static_cast<std::size_t>(b.index)].own_friction;
  if (own_a == kNoOwnFriction && own_b == kNoOwnFriction) return;
  contact->SetFriction(static_cast<float>(disc_pair_friction(own_a, own_b, model_.friction)));
}

void Box2DEngine::Listener::BeginContact(b2Contact* contact) {
  engine_.ages_.BeginContact(contact);
  // Box2D's first solve of a contact comes after it begins touching, so this is in time.
  engine_.apply_own_friction(contact);
}

void Box2DEngine::Listener::EndContact(b2Contact* contact) { engine_.ages_.EndContact(contact); }

void Box2DEngine::set_gravity(const Vec2& g) {
  world_->SetGravity(b2Vec2(static_cast<float>(to_box2d_length(g.x())), static_cast<float>(to_box2d_length(g.y()))));
}

void Box2DEngine::step() {
  for (const BodyForce& bf : body_forces_) bf.body->ApplyForceToCenter(bf.force, true);  // cleared by Step
  if (adhesion_.enabled()) apply_adhesion();
  if (model_.rolling_friction > 0.0 && !preparation_friction_) {
    rolling_.update(*world_, model_.rolling_friction, static_cast<float>(settings_.time_step_s));
  }
  world_->Step(static_cast<float>(settings_.time_step_s), settings_.velocity_iterations,
               settings_.position_iterations);
  ages_.forget_restored();  // restored ages of contacts that did not begin again are stale
  ++steps_;
}

// The state is Box2D's own floats, body by body in disc-id order (a rigid body once, at
// its first disc), then the kinematic walls, the contact ages and each touching contact's
// accumulated impulses, so a rebuilt world warm-starts as the saved one would have. What
// a rebuilt world cannot reproduce is its broad phase's pair order (the order of the
// contact solve) and the rolling joints' impulses (they are re-created at the next step):
// the checkpointing run continues on such a rebuilt world too, so a resumed run and an
// uninterrupted one stay bitwise the same.
void Box2DEngine::save_state(BinaryWriter& out) const {
  out.put(steps_);
  out.put(static_cast<std::uint64_t>(discs_.size()));
  const b2Body* previous = nullptr;
  for (const DiscRecord& d : discs_) {
    const bool moving = d.fixture && !d.fixed;
    out.put(static_cast<std::uint8_t>(moving));
    if (!moving || d.body == previous) continue;  // the discs of a rigid body follow its first
    previous = d.body;
    out.put(d.body->GetPosition());
    out.put(d.body->GetAngle());
    out.put(d.body->GetLinearVelocity());
    out.put(d.body->GetAngularVelocity());
  }
  out.put(static_cast<std::uint64_t>(segments_.size()));
  for (const SegmentRecord& s : segments_) {
    out.put(static_cast<std::uint8_t>(s.kinematic != nullptr));
    if (!s.kinematic) continue;
    out.put(s.kinematic->GetPosition());
    out.put(s.kinematic->GetLinearVelocity());
  }
  const auto ages = ages_.by_tags();
  out.put(static_cast<std::uint64_t>(ages.size()));
  for (const auto& [a, b, born] : ages) {
    out.put(a);
    out.put(b);
    out.put(born);
  }
  std::vector<std::pair<std::pair<std::uintptr_t, std::uintptr_t>, b2Contact*>> touching;
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (c->IsTouching()) touching.emplace_back(ContactAges::tags_of(c), c);
  }
  std::sort(touching.begin(), touching.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  out.put(static_cast<std::uint64_t>(touching.size()));
  for (const auto& [tags, c] : touching) {
    out.put(tags.first);
    out.put(tags.second);
    const b2Manifold* m = c->GetManifold();
    out.put(static_cast<std::int32_t>(m->pointCount));
    for (int k = 0; k < m->pointCount; ++k) {
      out.put(m->points[k].id.key);
      out.put(m->points[k].normalImpulse);
      out.put(m->points[k].tangentImpulse);
    }
  }
}

void Box2DEngine::load_state(BinaryReader& in) {
  steps_ = in.get<std::uint64_t>();
  if (in.get<std::uint64_t>() != discs_.size()) in.fail("a different number of discs");
  const b2Body* previous = nullptr;
  for (DiscRecord& d : discs_) {
    const bool moving = d.fixture && !d.fixed;
    if (in.get<std::uint8_t>() != static_cast<std::uint8_t>(moving)) in.fail("a disc removed or fixed differently");
    if (!moving || d.body == previous) continue;
    previous = d.body;
    const auto position = in.get<b2Vec2>();
    const auto angle = in.get<float>();
    d.body->SetTransform(position, angle);
    d.body->SetLinearVelocity(in.get<b2Vec2>());
    d.body->SetAngularVelocity(in.get<float>());
  }
  if (in.get<std::uint64_t>() != segments_.size()) in.fail("a different number of wall segments");
  for (SegmentRecord& s : segments_) {
    const bool kinematic = in.get<std::uint8_t>() != 0;
    if (kinematic != (s.kinematic != nullptr)) in.fail("a wall moving differently");
    if (!kinematic) continue;
    const auto position = in.get<b2Vec2>();
    s.kinematic->SetTransform(position, 0.0f);
    s.kinematic->SetLinearVelocity(in.get<b2Vec2>());
  }
  const auto n = in.get<std::uint64_t>();
  std::map<ContactAges::TagPair, std::uint64_t> born;
  for (std::uint64_t k = 0; k < n; ++k) {
    const auto a = in.get<std::uintptr_t>();
    const auto b = in.get<std::uintptr_t>();
    born[{a, b}] = in.get<std::uint64_t>();
  }
  ages_.restore(std::move(born));

  struct Impulses {
    std::int32_t count = 0;
    std::uint32_t key[b2_maxManifoldPoints] = {};
    float normal[b2_maxManifoldPoints] = {}, tangent[b2_maxManifoldPoints] = {};
  };
  std::map<std::pair<std::uintptr_t, std::uintptr_t>, Impulses> impulses;
  const auto n_touching = in.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < n_touching; ++k) {
    const auto a = in.get<std::uintptr_t>();
    const auto b = in.get<std::uintptr_t>();
    Impulses& imp = impulses[{a, b}];
    imp.count = in.get<std::int32_t>();
    if (imp.count < 0 || imp.count > b2_maxManifoldPoints) in.fail("a contact with an impossible point count");
    for (int p = 0; p < imp.count; ++p) {
      imp.key[p] = in.get<std::uint32_t>();
      imp.normal[p] = in.get<float>();
      imp.tangent[p] = in.get<float>();
    }
  }
  // A step of zero length finds the contacts and their manifolds without moving anything;
  // then the saved impulses go onto the matching manifold points, and the previous step's
  // 1/dt makes the next step warm-start from them.
  world_->Step(0.0f, settings_.velocity_iterations, settings_.position_iterations);
  for (b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    const auto it = impulses.find(ContactAges::tags_of(c));
    if (it == impulses.end()) continue;
    b2Manifold* m = c->GetManifold();
    for (int p = 0; p < m->pointCount; ++p) {
      for (int q = 0; q < it->second.count; ++q) {
        if (m->points[p].id.key != it->second.key[q]) continue;
        m->points[p].normalImpulse = it->second.normal[q];
        m->points[p].tangentImpulse = it->second.tangent[q];
      }
    }
  }
  (*world_).*member(WorldInvDt0{}) = static_cast<float>(1.0 / settings_.time_step_s);
}

void Box2DEngine::snapshot(DiscSnapshot& out) const {
  const std::size_t n = discs_.size();
  out.position.resize(n);
  out.velocity.resize(n);
  out.angular_velocity.resize(n);
  out.radius.resize(n);
  out.mass.resize(n);
  out.active.resize(n);
  out.fixed.resize(n);
  const double L = settings_.length_unit_m;
  for (std::size_t i = 0; i < n; ++i) {
    const DiscRecord& d = discs_[i];
    out.radius[i] = d.radius;
    out.mass[i] = d.mass;
    out.fixed[i] = d.fixed ? 1 : 0;
    out.active[i] = d.fixture ? 1 : 0;
    if (!d.fixture) continue;
    out.position[i] = centre_of(d);
    if (d.fixed) {
      out.velocity[i] = Vec2::Zero();
      out.angular_velocity[i] = 0.0;
    } else {
      const b2Vec2 v = d.body->GetLinearVelocityFromLocalPoint(d.local);
      out.velocity[i] = Vec2(v.x * L, v.y * L);
      out.angular_velocity[i] = d.body->GetAngularVelocity();
    }
  }
}

Vec2 Box2DEngine::centre_of(const DiscRecord& d) const {
  const double L = settings_.length_unit_m;
  if (d.fixed) {
    const b2Vec2 p = static_cast<const b2CircleShape*>(d.fixture->GetShape())->m_p;
    return Vec2(p.x * L, p.y * L);
  }
  const b2Vec2 p = d.body->GetWorldPoint(d.local);
  return Vec2(p.x * L, p.y * L);
}

void Box2DEngine::contacts(std::vector<Contact>& out) const {
  out.clear();
  const double L = settings_.length_unit_m;
  // Impulses are the solver's accumulated values of the last step; force = impulse / dt.
  const double impulse_to_newton = L / settings_.time_step_s;
  for (const b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (!c->IsTouching() || !c->IsEnabled()) continue;
    const b2Manifold* m = c->GetManifold();
    if (m->pointCount == 0) continue;
    BodyRef ra = decode(c->GetFixtureA());
    BodyRef rb = decode(c->GetFixtureB());
    bool flip = false;
    if (ra.kind != BodyRef::Kind::Disc) {  // keep a disc on side a
      std::swap(ra, rb);
      flip = true;
    }
    b2WorldManifold wm;
    c->GetWorldManifold(&wm);
    Contact k;
    k.a = ra.index;
    k.b = rb;
    double fn = 0.0, ft = 0.0;
    Vec2 point = Vec2::Zero();
    for (int p = 0; p < m->pointCount; ++p) {
      fn += m->points[p].normalImpulse * impulse_to_newton;
      ft += m->points[p].tangentImpulse * impulse_to_newton;
      point += Vec2(wm.points[p].x * L, wm.points[p].y * L);
    }
    point /= m->pointCount;
    Vec2 normal(wm.normal.x, wm.normal.y);  // Box2D: from A to B; tangent = cross(normal, 1)
    if (flip) {
      normal = -normal;
      ft = -ft;  // the tangent flips with the normal, and so does the force on the other body
    }
    k.normal = normal;
    k.point = point;
    k.normal_force = fn;
    k.tangential_force = ft;
    const double mu = c->GetFriction();
    k.sliding = fn > 0.0 && std::abs(ft) >= mu * fn * (1.0 - 1e-4);
    if (rolling_.size() > 0) {  // torque units: force x length, L^2 N m per Box2D unit
      k.rolling_moment = rolling_.moment_on(flip ? c->GetFixtureB() : c->GetFixtureA(),
                                            flip ? c->GetFixtureA() : c->GetFixtureB(),
                                            static_cast<float>(1.0 / settings_.time_step_s)) * L * L;
    }
    const DiscRecord& da = discs_[static_cast<std::size_t>(ra.index)];
    const Vec2 ca = centre_of(da);
    k.branch = rb.kind == BodyRef::Kind::Disc ? centre_of(discs_[static_cast<std::size_t>(rb.index)]) - ca
                                              : point - ca;
    if (adhesion_.enabled() && rb.kind == BodyRef::Kind::Disc) {
      const DiscRecord& db = discs_[static_cast<std::size_t>(rb.index)];
      if (!(da.fixed && db.fixed)) k.adhesion_force = adhesion_.force(k.branch.norm() - da.radius - db.radius, da.radius, db.radius);
    }
    k.age_s = static_cast<double>(ages_.age_in_steps(c)) * settings_.time_step_s;
    out.push_back(k);
  }
}

std::size_t Box2DEngine::touching_contact_count() const {
  std::size_t n = 0;
  for (const b2Contact* c = world_->GetContactList(); c; c = c->GetNext()) {
    if (c->IsTouching() && c->GetManifold()->pointCount > 0) ++n;
  }
  return n;
}

}  // namespace tiltbox
