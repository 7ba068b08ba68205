# HIL: the CiA 402 master, six simulated drives and the NDI tracker over a real kernel's
# SocketCAN (vcan0) and pty, inside a qemu guest booting Debian's PREEMPT_RT kernel
# (scripts/hil/run.sh). The guest programs are plain, statically linked mains.
#
# Extending the payload (e.g. the runtime loop, issue 7): add the target to OGPOE_HIL_PAYLOAD
# and a `step <name> ./<binary> ...` line to tests/hil/guest/steps.sh.
if(CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  return()  # the guest is qemu-system-x86_64 with Debian's amd64 rt kernel
endif()
if(OGPOE_SANITIZE)
  return()  # sanitizer runtimes cannot be linked statically; the release build runs the HIL test
endif()
set(OGPOE_HIL_PAYLOAD ogpoe_hil_master ogpoe_hil_drives ogpoe_hil_tracker ogpoe_hil_candump_check
    ogpoe_hil_socketcan)

foreach(prog IN ITEMS master drives tracker candump_check socketcan ctr_tracker can_error)
  add_executable(ogpoe_hil_${prog} hil_${prog}.cpp)
  target_link_libraries(ogpoe_hil_${prog} PRIVATE ogpoe::hal ogpoe::sim_devices ogpoe::ctr)
  ogpoe_apply_warnings(ogpoe_hil_${prog})
  # Static: the guest is a busybox initramfs without a C++ runtime.
  target_link_options(ogpoe_hil_${prog} PRIVATE -static)
endforeach()

set(_hil_bins "")
foreach(t IN LISTS OGPOE_HIL_PAYLOAD)
  list(APPEND _hil_bins $<TARGET_FILE:${t}>)
endforeach()
add_test(NAME hil_qemu_vcan
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/hil/run.sh
          --scratch ${CMAKE_BINARY_DIR}/hil-scratch
          --steps ${CMAKE_CURRENT_SOURCE_DIR}/guest/steps.sh
          ${_hil_bins})
# Skipped (77) when qemu or a Debian package is unavailable, with the reason printed.
set_tests_properties(hil_qemu_vcan PROPERTIES LABELS hil TIMEOUT 180 SKIP_RETURN_CODE 77)

# The robot test: ogpoe-robot itself (static, as installed) with the drives and the CTR tracker
# as separate processes, the fault runs, and the comparison with the in-process lock-step run.
if(TARGET ogpoe-robot AND TARGET ogpoe-ctr-experiments)
  target_link_options(ogpoe_opview PRIVATE -static)
  add_test(NAME hil_qemu_robot
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/hil/robot.sh
            --scratch ${CMAKE_BINARY_DIR}/hil-scratch-robot
            --reference $<TARGET_FILE:ogpoe-ctr-experiments>
            --steps ${CMAKE_CURRENT_SOURCE_DIR}/guest/robot_steps.sh
            $<TARGET_FILE:ogpoe-robot> $<TARGET_FILE:ogpoe_opview>
            $<TARGET_FILE:ogpoe_hil_drives> $<TARGET_FILE:ogpoe_hil_ctr_tracker>
            $<TARGET_FILE:ogpoe_hil_can_error> $<TARGET_FILE:ogpoe_hil_candump_check>
            ${CMAKE_CURRENT_SOURCE_DIR}/guest/robot-hil.conf)
  # One guest at a time: each takes both cores under TCG.
  # TIMEOUT: two guest runs when the first one ran starved (scripts/hil/robot.sh).
  set_tests_properties(hil_qemu_robot PROPERTIES LABELS hil TIMEOUT 2000 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK qemu_guest)
  set_tests_properties(hil_qemu_vcan PROPERTIES RESOURCE_LOCK qemu_guest)
  # The guest's 1 kHz loop needs the host's cores: run beside the other tests (ctest -j2 starts it
  # first once it has timing data, or given a high COST) it missed the drives' heartbeat (wake
  # latency p99 9.9 ms, "fault heartbeat timeout", 7 of 30 steps failed; measured 2026-12-21).
  # Alone it passes; RUN_SERIAL keeps it alone whatever order ctest picks.
  set_tests_properties(hil_qemu_robot hil_qemu_vcan PROPERTIES RUN_SERIAL TRUE)
endif()
