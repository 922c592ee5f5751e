# The sources of the flight library (vpflip::control) that compile without exceptions or RTTI
# today (-fno-exceptions -fno-rtti, docs/embedded.md), relative to cpp/src. The host's
# exception-free test (tests/noexcept) and the Cortex-M7 build compile exactly these; a source
# joins the list once it builds there. The rest of vpflip::control still throws from its
# constructors and is host-only until then.
set(VPFLIP_FLIGHT_NOEXCEPT_SOURCES
  config_error.cpp
  params.cpp
  so3.cpp
  hermite_table.cpp
  allocation.cpp
  allocation_solve.cpp
  model/euler.cpp
  model/sdc.cpp
  model/paper_so3.cpp
  model/so3_sdc.cpp
  linalg/dense_lu.cpp
  riccati/lyapunov_kron.cpp
  riccati/care_solver.cpp
  riccati/care_candidate.cpp
  riccati/care_newton.cpp
  riccati/care_sign.cpp
  riccati/care_doubling.cpp
  riccati/care_diagnose.cpp
  riccati/care_text_options.cpp
  control/controller.cpp
  control/desired_attitude.cpp
  control/translation_lqr.cpp
  control/attitude_sdre.cpp
  control/regulation_config.cpp
  control/geometric_sdre.cpp
  control/gpgv.cpp
  control/so3_sdre.cpp
  control/lee.cpp
  control/sddre_tracker_view.cpp
)
