#include "formtune/tuning/gains/resume.hpp"

namespace formtune::tuning {

const HistoryRow* ResumeHistory::find(int cascade, int index) const {
  if (cascade < 0 || cascade >= static_cast<int>(cascades.size())) return nullptr;
  const auto& rows = cascades[static_cast<std::size_t>(cascade)];
  if (index < 0 || index >= static_cast<int>(rows.size())) return nullptr;
  return &rows[static_cast<std::size_t>(index)];
}

}  // namespace formtune::tuning
