#pragma once
// When each touching Box2D contact began, for the contact list's age. Box2D reports the
// start and end of touching through its contact listener; the adapter only counts steps.
#include <cstdint>
#include <unordered_map>

#include <box2d/b2_world_callbacks.h>

namespace tiltbox {

class ContactAges final : public b2ContactListener {
 public:
  explicit ContactAges(const std::uint64_t& step_counter) : step_(step_counter) {}

  void BeginContact(b2Contact* contact) override { born_[contact] = step_; }
  void EndContact(b2Contact* contact) override { born_.erase(contact); }

  /// Steps since `contact` began touching (0 for one unknown to the listener).
  std::uint64_t age_in_steps(const b2Contact* contact) const {
    const auto it = born_.find(contact);
    return it == born_.end() ? 0 : step_ - it->second;
  }

 private:
  const std::uint64_t& step_;  ///< the engine's step count, read at each callback
  std::unordered_map<const b2Contact*, std::uint64_t> born_;
};

}  // namespace tiltbox
