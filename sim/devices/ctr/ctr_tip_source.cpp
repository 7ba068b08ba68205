#include "ogpoe/sim/ctr_tip_source.hpp"

namespace ogpoe::sim {

bool CtrTipSource::tip_position_m(std::uint64_t, double position_m[3]) noexcept {
  for (std::size_t j = 0; j < hal::canopen::kCtrJoints; ++j) {
    const SimCia402Drive* d = drives_.by_node(table_[j].node_id);
    if (d == nullptr) return false;
    q_(static_cast<Eigen::Index>(j)) = table_[j].to_unit(d->position_counts());
  }
  ctr::TipState tip{};
  if (robot_.move_to(q_, tip) != Status::Ok) return false;
  for (int i = 0; i < 3; ++i) position_m[i] = tip.position_m(i);
  return true;
}

}  // namespace ogpoe::sim
