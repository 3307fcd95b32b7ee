#pragma once
// When each touching Box2D contact began, for the contact list's age. Box2D reports the
// start and end of touching through its contact listener; the adapter only counts steps.
// For checkpoints the ages are keyed by the two fixtures' tags (disc and segment ids),
// which, unlike contact pointers, mean the same in a rebuilt world.
#include <algorithm>
#include <cstdint>
#include <map>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include <box2d/b2_contact.h>
#include <box2d/b2_fixture.h>
#include <box2d/b2_world_callbacks.h>

namespace tiltbox {

class ContactAges final : public b2ContactListener {
 public:
  using TagPair = std::pair<std::uintptr_t, std::uintptr_t>;  ///< ordered: first < second

  explicit ContactAges(const std::uint64_t& step_counter) : step_(step_counter) {}

  void BeginContact(b2Contact* contact) override {
    std::uint64_t born = step_;
    if (!restored_.empty()) {  // the first contacts of a world rebuilt from a checkpoint
      const auto it = restored_.find(tags_of(contact));
      if (it != restored_.end()) {
        born = it->second;
        restored_.erase(it);
      }
    }
    born_[contact] = born;
  }
  void EndContact(b2Contact* contact) override { born_.erase(contact); }

  /// Steps since `contact` began touching (0 for one unknown to the listener).
  std::uint64_t age_in_steps(const b2Contact* contact) const {
    const auto it = born_.find(contact);
    return it == born_.end() ? 0 : step_ - it->second;
  }

  /// Every touching contact's fixture tags and birth step, sorted by tags.
  std::vector<std::tuple<std::uintptr_t, std::uintptr_t, std::uint64_t>> by_tags() const {
    std::vector<std::tuple<std::uintptr_t, std::uintptr_t, std::uint64_t>> out;
    out.reserve(born_.size());
    for (const auto& [contact, born] : born_) {
      const TagPair t = tags_of(const_cast<b2Contact*>(contact));
      out.emplace_back(t.first, t.second, born);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  /// Birth steps for contacts that the rebuilt world will report as beginning; the ones
  /// that never begin again are dropped after the next step.
  void restore(std::map<TagPair, std::uint64_t> born) { restored_ = std::move(born); }
  void forget_restored() { restored_.clear(); }

  /// A contact's two fixture tags, ordered: its key in checkpoints.
  static TagPair tags_of(b2Contact* contact) {
    const std::uintptr_t a = contact->GetFixtureA()->GetUserData().pointer;
    const std::uintptr_t b = contact->GetFixtureB()->GetUserData().pointer;
    return a < b ? TagPair{a, b} : TagPair{b, a};
  }

 private:
  const std::uint64_t& step_;  ///< the engine's step count, read at each callback
  std::unordered_map<const b2Contact*, std::uint64_t> born_;
  std::map<TagPair, std::uint64_t> restored_;
};

}  // namespace tiltbox
