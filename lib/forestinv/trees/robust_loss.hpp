#pragma once
// The robust loss of the geometric fits, by its fit_dbh.robust_loss name.
// Internal to the trees module: Ceres is its private dependency, so only its
// .cpp files include this header.
#include <ceres/loss_function.h>

#include <memory>
#include <string>

namespace forestinv::trees {

// Huber and Cauchy both leave residuals below scale_m quadratic (ordinary
// least squares for the noise) and damp larger ones: branch points and mixed
// returns that survived RANSAC pull less than linearly (Huber) or hardly at
// all (Cauchy). "none" gives nullptr (plain least squares). Throws Error
// naming fit_dbh.robust_loss for any other name.
std::unique_ptr<ceres::LossFunction> MakeRobustLoss(const std::string& name, double scale_m);

}  // namespace forestinv::trees
