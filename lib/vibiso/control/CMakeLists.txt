# control: the cancellation controllers, by family, and the feedforward design that holds any of
# them (feedforward_design.h). In-memory types only.
#   adaptive/  time-domain adaptive: multiple-error LMS, RLS, clear-box sine/cosine and adaptive
#              basis, frequency tracking (Agrawal & Chen 2004 sec. 3.1-3.2)
#   batch/     batch repetitive: learning laws, partial-cancellation QP, frequency-domain clear
#              box (sec. 3.3), adjoint MIMO repetitive control (Hätönen et al. 2007)
#   lq/        Riccati equations, LQR + optimal preview (Hampton et al. 1992), Table I
vibiso_module(control
  plant_fir.cc
  adaptive/band_filter.cc
  adaptive/me_lms.cc
  adaptive/rls.cc
  adaptive/disturbance_effect_filter.cc
  adaptive/basis_delays.cc
  adaptive/frequency_tracker.cc
  adaptive/sine_cosine.cc
  adaptive/adaptive_basis.cc
  batch/learning_gain.cc
  batch/partial_cancellation.cc
  batch/frequency_domain_clear_box.cc
  batch/adjoint_rc.cc
  batch/robust_convergence.cc
  lq/riccati.cc
  lq/lq_preview.cc
  lq/lq_table1.cc
  lq/lqff_controller.cc
  lq/lqff_implementation.cc
  lq/lqff_predictor.cc
  feedforward_design.cc
)
target_link_libraries(vibiso_control
  PUBLIC vibiso::core vibiso::dsp vibiso::ident
  PRIVATE PkgConfig::NLOPT ${LAPACK_LIBRARIES})
# lq/lqff_implementation: the zero-order hold of plant/c2d.h.
target_link_libraries(vibiso_control PUBLIC vibiso::plant)
