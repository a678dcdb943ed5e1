#include "forestinv/trees/robust_loss.hpp"

#include "forestinv/core/error.hpp"

namespace forestinv::trees {

std::unique_ptr<ceres::LossFunction> MakeRobustLoss(const std::string& name, double scale_m) {
  if (name == "huber") return std::make_unique<ceres::HuberLoss>(scale_m);
  if (name == "cauchy") return std::make_unique<ceres::CauchyLoss>(scale_m);
  if (name == "none") return nullptr;
  throw Error("fit_dbh.robust_loss: unknown loss \"" + name + "\" (huber, cauchy or none)");
}

}  // namespace forestinv::trees
