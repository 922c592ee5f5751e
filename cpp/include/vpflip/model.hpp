#pragma once
/// @file model.hpp
/// Quadrotor dynamics of paper section 2 and the SDC pairs of section 3 (one header per model):
///  - model/euler.hpp: eq. 6, Euler angles with J(xi2) = W^T I W and the Coriolis matrix C;
///  - model/paper_so3.hpp: eq. 7 exactly as printed (Rdot = R hat(xi2dot));
///  - model/rigid_body.hpp: beyond the paper, Rdot = R hat(Omega), I Omegadot + Omega x I Omega = tau;
///  - model/sdc.hpp: the SDC pairs of eqs. 22-23.

#include <vpflip/model/euler.hpp>
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/model/rigid_body.hpp>
#include <vpflip/model/sdc.hpp>
