# cncfnn_core: the algorithms (network, learning, conditioning, controllers,
# supervisor logic). Links only Eigen: no I/O, no logging, no YAML.
add_library(cncfnn_core STATIC
  learning_phase.cpp
  fnn_shape.cpp
  fnn_params.cpp
  fnn_defaults.cpp
  fnn_network.cpp
  recursive_least_squares.cpp
  combined_learning_config.cpp
  combined_learner.cpp
  fnn_model.cpp
  fnn_error_wall.cpp
  fnn_feed_controller.cpp
  fnn_model_text.cpp
)
cncfnn_layer(cncfnn_core core)
target_link_libraries(cncfnn_core PUBLIC Eigen3::Eigen)
cncfnn_set_warnings(cncfnn_core)
target_sources(cncfnn_core PRIVATE
  force_conditioner.cpp
  pi_feed_controller.cpp
  constant_feed_controller.cpp
)
target_sources(cncfnn_core PRIVATE override_shaper.cpp safety_supervisor.cpp)
target_sources(cncfnn_core PRIVATE fnn5_membership.cpp lee_teng_network.cpp gain_phase_margin.cpp)
target_sources(cncfnn_core PRIVATE
  riccati_lyapunov.cpp
  consequent_membership.cpp
  robust_neuro_fuzzy_controller.cpp
)
target_sources(cncfnn_core PRIVATE fopdt_identification.cpp)
target_sources(cncfnn_core PRIVATE pi_margin_tuning.cpp)
# Forward kernels: the AVX2+FMA one is its own translation unit (x86-64 only),
# chosen at run time by cpu_has_avx2_fma(); the rest of the library stays baseline.
target_sources(cncfnn_core PRIVATE forward_kernel.cpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(cncfnn_core PRIVATE gaussian_min_2x7_avx2.cpp)
  set_source_files_properties(gaussian_min_2x7_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  target_compile_definitions(cncfnn_core PRIVATE CNCFNN_HAVE_AVX2_KERNEL=1)
endif()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(cncfnn_core PRIVATE rls_avx2.cpp)
  set_source_files_properties(rls_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
endif()
target_sources(cncfnn_core PRIVATE regularized_rls2.cpp process_gain_estimator.cpp)
target_sources(cncfnn_core PRIVATE mpc_force_controller.cpp)
