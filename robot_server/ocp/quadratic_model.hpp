#pragma once
// A second-order model of a scalar function of (x, u) that cost and penalty terms add into in
// place.

#include "robot_server/ocp/types.hpp"

namespace tether {

/// value + dx' dx_vec + du' du_vec + 1/2 [dx; du]' [dxx dux'; dux duu] [dx; du].
struct QuadraticModel {
  QuadraticModel() = default;
  QuadraticModel(int nx, int nu) : dx(nx), du(nu), dxx(nx, nx), duu(nu, nu), dux(nu, nx) {
    setZero();
  }

  void setZero() {
    value = 0.0;
    dx.setZero();
    du.setZero();
    dxx.setZero();
    duu.setZero();
    dux.setZero();
  }

  double value = 0.0;
  Vector dx;
  Vector du;
  Matrix dxx;
  Matrix duu;
  Matrix dux;
};

}  // namespace tether
