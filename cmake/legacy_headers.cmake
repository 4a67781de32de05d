# The include paths of mmrel before its folders by concern (issue 29): mmrel/core/arm.hpp is now
# mmrel/core/kinematics/arm.hpp. Each old path is installed as a forwarding header that includes the
# new one and warns once, so research code keeps compiling while it moves (docs/architecture.md,
# "Migration"). The kernel's internals (kernel.hpp, stream.hpp, block_runner.hpp) and the paper's
# printed values (paper.hpp) were never meant to be public and have no forwarding header.
set(MMREL_LEGACY_HEADERS
    core/arm.hpp                 core/kinematics/arm.hpp
    core/arm_limit_state.hpp     core/form/arm_limit_state.hpp
    core/arm_reliability.hpp     core/first_order/arm_reliability.hpp
    core/bivariate_normal.hpp    core/normal/bivariate_normal.hpp
    core/bound_methods.hpp       core/bounds/bound_methods.hpp
    core/calibration.hpp         core/kinematics/calibration.hpp
    core/correlation.hpp         core/first_order/correlation.hpp
    core/error.hpp               core/base/error.hpp
    core/form.hpp                core/form/form.hpp
    core/ik.hpp                  core/kinematics/ik.hpp
    core/improved_bounds.hpp     core/bounds/improved_bounds.hpp
    core/input_file.hpp          core/io/input_file.hpp
    core/joint_exceedance.hpp    core/first_order/joint_exceedance.hpp
    core/leader_follower.hpp     core/kinematics/leader_follower.hpp
    core/limit_state.hpp         core/form/limit_state.hpp
    core/lp_bounds.hpp           core/bounds/lp_bounds.hpp
    core/normal.hpp              core/normal/normal.hpp
    core/outcrossing.hpp         core/first_order/outcrossing.hpp
    core/pose.hpp                core/kinematics/pose.hpp
    core/random_model.hpp        core/kinematics/random_model.hpp
    core/scenario.hpp            core/io/scenario.hpp
    core/step_exceedance.hpp     core/first_order/step_exceedance.hpp
    core/system_bounds.hpp       core/bounds/system_bounds.hpp
    core/system_geometry.hpp     core/geometry/system_geometry.hpp
    core/system_reliability.hpp  core/analysis/system_reliability.hpp
    core/system_structure.hpp    core/bounds/system_structure.hpp
    core/task_geometry.hpp       core/geometry/task_geometry.hpp
    core/task_reliability.hpp    core/analysis/task_reliability.hpp
    core/trajectory.hpp          core/kinematics/trajectory.hpp
    core/trivariate_normal.hpp   core/normal/trivariate_normal.hpp
    mc/checkpoint.hpp            mc/io/checkpoint.hpp
    mc/design.hpp                mc/verify/design.hpp
    mc/estimate.hpp              mc/estimators/estimate.hpp
    mc/importance_sampling.hpp   mc/estimators/importance_sampling.hpp
    mc/mpi.hpp                   mc/mpi/mpi.hpp
    mc/process_group.hpp         mc/engine/process_group.hpp
    mc/rare_event.hpp            mc/estimators/rare_event.hpp
    mc/report_json.hpp           mc/io/report_json.hpp
    mc/sampler.hpp               mc/estimators/sampler.hpp
    mc/sensitivity.hpp           mc/verify/sensitivity.hpp
    mc/subset_simulation.hpp     mc/estimators/subset_simulation.hpp
    mc/system.hpp                mc/engine/system.hpp
    mc/system_limit_state.hpp    mc/engine/system_limit_state.hpp
    mc/task.hpp                  mc/engine/task.hpp
    mc/verify.hpp                mc/verify/verify.hpp)

# Writes the forwarding headers under DIR/mmrel and installs them beside the public headers.
function(mmrel_install_legacy_headers dir)
  list(LENGTH MMREL_LEGACY_HEADERS count)
  math(EXPR last "${count} - 1")
  foreach(i RANGE 0 ${last} 2)
    math(EXPR j "${i} + 1")
    list(GET MMREL_LEGACY_HEADERS ${i} old)
    list(GET MMREL_LEGACY_HEADERS ${j} new)
    if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${new})
      message(FATAL_ERROR "legacy header mmrel/${old}: its new path ${new} does not exist")
    endif()
    file(WRITE ${dir}/mmrel/${old}
         "#pragma once\n"
         "// Deprecated include path: use \"mmrel/${new}\" (docs/architecture.md, Migration).\n"
         "#pragma GCC warning \"mmrel/${old} is deprecated: include mmrel/${new}\"\n"
         "#include \"mmrel/${new}\"\n")
    get_filename_component(subdir ${old} DIRECTORY)
    install(FILES ${dir}/mmrel/${old} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mmrel/${subdir})
  endforeach()
endfunction()
