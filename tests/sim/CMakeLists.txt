# Simulation scenarios run by ctest (DESIGN.md §10, rung 2).
set(SIM $<TARGET_FILE:swarmsat-sim>)
set(RUN ${CMAKE_CURRENT_SOURCE_DIR}/run_scenario.cmake)
set(OUTS ${CMAKE_CURRENT_BINARY_DIR}/out)

function(swarmsat_sim_test name)
  cmake_parse_arguments(T "" "SCENARIO;COMPARE_WITH;EXPECT_EXIT" "ARGS;CHECKS;DEPENDS;TWINS;LOG_LINES" ${ARGN})
  set(defs -DSIM=${SIM} -DSCENARIO=${T_SCENARIO} -DOUT=${OUTS}/${name})
  if(T_ARGS)
    string(REPLACE ";" "\\;" a "${T_ARGS}")
    list(APPEND defs "-DARGS=${a}")
  endif()
  if(T_CHECKS)
    string(REPLACE ";" "\\;" c "${T_CHECKS}")
    list(APPEND defs "-DCHECKS=${c}")
  endif()
  if(T_TWINS)
    string(REPLACE ";" "\\;" w "${T_TWINS}")
    list(APPEND defs "-DTWINS=${w}")
  endif()
  if(T_LOG_LINES)
    string(REPLACE ";" "\\;" l "${T_LOG_LINES}")
    list(APPEND defs "-DLOG_LINES=${l}")
  endif()
  if(T_COMPARE_WITH)
    list(APPEND defs -DCOMPARE_WITH=${OUTS}/${T_COMPARE_WITH})
  endif()
  if(DEFINED T_EXPECT_EXIT)
    list(APPEND defs -DEXPECT_EXIT=${T_EXPECT_EXIT})
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${RUN})
  if(T_DEPENDS)
    set_tests_properties(${name} PROPERTIES DEPENDS "${T_DEPENDS}")
  endif()
endfunction()

set(TRIO ${CMAKE_CURRENT_SOURCE_DIR}/trio_2h.json)
# Heartbeats at t = 0, 60, ..., 7200 s: 121 (cera beats every 30 s: 241).
swarmsat_sim_test(sim_trio_process SCENARIO ${TRIO} ARGS --launch process
  CHECKS "littlefoot:heartbeats:EQ:121" "cera:heartbeats:EQ:241" "*:exit_code:EQ:0"
         "*:tasks.health.overruns:EQ:0" "*:tasks.health.runs:EQ:7201"
         "*:last_mode:EQ:nominal" "*:watchdog_resets:EQ:0")
swarmsat_sim_test(sim_trio_process_again SCENARIO ${TRIO} ARGS --launch process
  COMPARE_WITH sim_trio_process DEPENDS sim_trio_process)
swarmsat_sim_test(sim_trio_thread SCENARIO ${TRIO} ARGS --launch thread
  COMPARE_WITH sim_trio_process DEPENDS sim_trio_process)
# Strict lockstep (no run-ahead horizon: every wait a round trip) must give
# the very same log as the default horizon.
swarmsat_sim_test(sim_trio_strict_lockstep SCENARIO ${TRIO} ARGS --quantum-s 0
  COMPARE_WITH sim_trio_process DEPENDS sim_trio_process)
swarmsat_sim_test(sim_bad_scenario SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/bad_scenario.json
  EXPECT_EXIT 2)

if(SWARMSAT_AN386_ELF)
  # The Cortex-M4F image flies next to two host nodes for 35 simulated minutes;
  # cera has qemu1's settings, so both must say the same things at the same times.
  swarmsat_sim_test(sim_qemu_trio SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/qemu_trio.json
    ARGS --qemu-elf ${SWARMSAT_AN386_ELF} TWINS "qemu1=cera"
    CHECKS "qemu1:heartbeats:GE:30" "qemu1:exit_code:EQ:0" "qemu1:clean_shutdown:EQ:ON"
           "*:exit_code:EQ:0" "*:tasks.health.overruns:EQ:0")
  set_tests_properties(sim_qemu_trio PROPERTIES TIMEOUT 600)
  # Issue 7 with the M4F image: the V-R3x swarm shortened to 40 min, petrie
  # under QEMU: ranged every 5 s by littlefoot, the bulk link test's
  # receiver (every byte checked on the image), sharing states both ways.
  swarmsat_sim_test(sim_qemu_swarm SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/qemu_swarm.json
    ARGS --qemu-elf ${SWARMSAT_AN386_ELF}
    CHECKS "*:exit_code:EQ:0" "*:clean_shutdown:EQ:ON" "littlefoot:ranges:GE:900" "littlefoot:range_failures:EQ:0"
           "petrie:sband_rx:GE:900" "littlefoot:bulk_complete:EQ:3" "petrie:bulk_received:EQ:3"
           "petrie:bulk_data_errors:EQ:0" "petrie:state_broadcasts:GE:5" "littlefoot:team_predictions:GE:60"
           "*:tasks.sband.overruns:EQ:0"
    LOG_LINES "BULK node=petrie from=58 .* errors=0" "SHARE node=petrie" "TEAM node=petrie peer=58"
              "SBAND node=petrie leader=58")
  set_tests_properties(sim_qemu_swarm PROPERTIES TIMEOUT 600)
endif()

# Power cut and reset line: the boot record survives, the node boots into safe
# mode (unexpected reset) and leaves it after its dwell; threads give the same log.
set(CUT ${CMAKE_CURRENT_SOURCE_DIR}/power_cut.json)
swarmsat_sim_test(sim_power_cut SCENARIO ${CUT}
  CHECKS "petrie:boots:EQ:2" "cera:boots:EQ:2" "littlefoot:boots:EQ:1" "*:last_mode:EQ:nominal"
         "petrie:mode_changes:EQ:4" "*:exit_code:EQ:0" "*:clean_shutdown:EQ:ON")
swarmsat_sim_test(sim_power_cut_thread SCENARIO ${CUT} ARGS --launch thread
  COMPARE_WITH sim_power_cut DEPENDS sim_power_cut)

# The UHF beacon: every 30 s once deploy is over (60, 90, ..., 600 s: 19),
# none from the node without a radio model (its init fails and is counted).
swarmsat_sim_test(sim_beacon SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/beacon.json
  CHECKS "littlefoot:radio_tx:EQ:19" "petrie:radio_tx:EQ:19" "cera:radio_tx:EQ:0"
         "*:tasks.beacon.overruns:EQ:0" "*:exit_code:EQ:0" "*:clean_shutdown:EQ:ON")

# Issue 4 acceptance: three satellites in a V-R3x orbit, Stanford and CMU for
# a day, each station with its operator tool (Stanford's runs a command
# script); tests/sim/check_ground_run.cpp says what is checked.
add_executable(check_ground_run check_ground_run.cpp)
target_link_libraries(check_ground_run PRIVATE swarmsat_ground_lib)
set(GROUND_RUN ${CMAKE_CURRENT_SOURCE_DIR}/run_ground_scenario.sh $<TARGET_FILE:swarmsat-sim>
    $<TARGET_FILE:swarmsat-ground> $<TARGET_FILE:check_ground_run>
    ${CMAKE_CURRENT_SOURCE_DIR}/vr3x_ground.json)
add_test(NAME sim_vr3x_ground_day
  COMMAND ${GROUND_RUN} ${OUTS}/sim_vr3x_ground_day ${PROJECT_SOURCE_DIR}/tests/keys/test-command.key
          ${CMAKE_CURRENT_SOURCE_DIR}/vr3x_ground.script stanford cmu
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(sim_vr3x_ground_day PROPERTIES TIMEOUT 600)
# The same run again, with the tools in the loop: byte-identical logs.
add_test(NAME sim_vr3x_ground_day_again
  COMMAND ${CMAKE_COMMAND} -E env COMPARE_WITH=${OUTS}/sim_vr3x_ground_day
          ${GROUND_RUN} ${OUTS}/sim_vr3x_ground_day_again ${PROJECT_SOURCE_DIR}/tests/keys/test-command.key
          ${CMAKE_CURRENT_SOURCE_DIR}/vr3x_ground.script stanford cmu
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(sim_vr3x_ground_day_again PROPERTIES TIMEOUT 600 DEPENDS sim_vr3x_ground_day)

# Issue 5 acceptance (bulk downlink): a day of one satellite's flight log
# fetched through Stanford from t = 24 h on, 5 % of packets dropped;
# tests/sim/check_downlink_run.cpp compares the ground's archive and CSVs
# with the satellite's flash image record by record.
add_executable(check_downlink_run check_downlink_run.cpp)
target_link_libraries(check_downlink_run PRIVATE swarmsat_ground_lib)
add_test(NAME sim_vr3x_downlink
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_downlink_scenario.sh $<TARGET_FILE:swarmsat-sim>
          $<TARGET_FILE:swarmsat-ground> $<TARGET_FILE:check_downlink_run>
          ${CMAKE_CURRENT_SOURCE_DIR}/vr3x_downlink.json ${OUTS}/sim_vr3x_downlink
          ${PROJECT_SOURCE_DIR}/tests/keys/test-command.key stanford littlefoot 58 86400 4000
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(sim_vr3x_downlink PROPERTIES TIMEOUT 900)

# Issue 5 item 6, end to end: the dosimeter's bus held low by a latched-up
# device for 20 min (then power-cycled), and a releasable glitch later: the
# dosimeter is backed off and isolated, the rest of the satellite runs on
# time, readings resume after the release; the releasable one is freed by
# the backend's recovery without a failed reading.
swarmsat_sim_test(sim_i2c_stuck SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/i2c_stuck.json
  CHECKS "sat:exit_code:EQ:0" "sat:heartbeats:EQ:61" "sat:i2c_stuck:GE:5" "sat:i2c_recovery_attempts:GE:5"
         "sat:i2c_recoveries:GE:1" "sat:tasks.heartbeat.overruns:EQ:0" "sat:tasks.dosimeter.overruns:EQ:0"
  LOG_LINES "sat fault i2c sda_low bus=0 kind=latched" "DOSIMETER node=sat event=isolated"
            "sat fault i2c sda_released bus=0" "DOSIMETER node=sat event=recovered")

# Issue 6, items 2-5 end to end: the truth orbit, the GPS receiver model
# (EN_GPS on at nominal, t = 61 s, a fix 29 s later, 1 Hz), the flight GPS
# driver switching it to binary, and the on-board EKF, whose NAV estimate
# the simulator compares with the truth (10 m fixes; the filter ~2.5 m).
swarmsat_sim_test(sim_gps_truth SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/gps_truth.json
  CHECKS "sat:exit_code:EQ:0" "sat:gps_epochs:GE:3530" "sat:gps_epochs:LE:3540" "sat:gps_fixes:GE:3500"
         "sat:gps_commands:GE:1" "sat:nav_reports:GE:55" "sat:nav_err_rms_m:LE:5" "sat:nav_err_max_m:LE:12"
  LOG_LINES "sat power gps on" "NAV node=sat gps_ms=")

# Issue 6 acceptance scenario: the main job itself (`make sim`), three
# satellites for a day on the high-fidelity truth with GPS on; each one's
# on-board estimate against the truth (summary, out/.../nav.png). Cera's
# receiver has a 20-minute outage at 12 h: the filter coasts through it.
swarmsat_sim_test(sim_vr3x_day SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/vr3x.json
  CHECKS "*:exit_code:EQ:0" "*:clean_shutdown:EQ:ON" "*:nav_reports:GE:1400" "*:nav_beats_fix_pct:GE:92"
         "littlefoot:nav_conv_err_rms_m:LE:4" "petrie:nav_conv_err_rms_m:LE:4" "cera:nav_conv_err_rms_m:LE:6"
         "*:nav_conv_vel_err_rms_mps:LE:0.05" "littlefoot:nav_conv_err_max_m:LE:10" "cera:nav_conv_err_max_m:LE:100"
         "*:tasks.nav.overruns:EQ:0" "*:gps_fix_err_rms_m:GE:15")
set_tests_properties(sim_vr3x_day PROPERTIES TIMEOUT 600)

# Issue 7, end to end (short; the two-day V-R3x swarm is still to come): the
# three deployed together with GPS, the EKF and the SX1280; the leader
# ranges with each teammate every 5 s (RANGE lines against the truth
# distance, calibration against both ends' filters), states are shared.
swarmsat_sim_test(sim_swarm_sband SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/swarm_sband.json
  CHECKS "*:exit_code:EQ:0" "littlefoot:ranges:GE:2800" "littlefoot:ranging_answered:GE:2800"
         "littlefoot:range_cal_conv_err_rms_m:LE:4" "littlefoot:range_err_rms_m:GE:5" "petrie:sband_rx:GE:1000"
         "cera:sband_rx:GE:1000" "*:tasks.sband.overruns:EQ:0"
  LOG_LINES "RANGE node=littlefoot peer=59" "RANGE node=littlefoot peer=60" "SBAND node=petrie leader=58")
set_tests_properties(sim_swarm_sband PROPERTIES TIMEOUT 600)

# Issue 7 acceptance (scenarios/vr3x-swarm.json, `make swarm` for the two
# days), its first three hours here: every exchange answered, the bulk link
# test at >= 50 kb/s within 10 km with every byte right, the thesis' state
# sharing (predictions within the 10 m tolerance >= 80 %, twice it >= 99 %;
# a broadcast every >= 90 s, i.e. >= 3x sim_swarm_fixes' <= 30 s).
swarmsat_sim_test(sim_vr3x_swarm SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/vr3x-swarm.json ARGS --duration-s 10800
  CHECKS "*:exit_code:EQ:0" "*:clean_shutdown:EQ:ON" "littlefoot:ranges:GE:4280" "littlefoot:range_failures:EQ:0"
         "littlefoot:bulk_complete:EQ:6" "littlefoot:bulk_goodput_10km_min_bps:GE:50000" "petrie:bulk_data_errors:EQ:0"
         "cera:bulk_data_errors:EQ:0" "petrie:bulk_received:EQ:3" "cera:bulk_received:EQ:3"
         "*:team_contact_within_tol_pct:GE:80" "*:team_contact_within_2tol_pct:GE:99" "*:state_broadcast_interval_s:GE:90"
         "*:tasks.sband.overruns:EQ:0" "*:nav_conv_err_rms_m:LE:4")
set_tests_properties(sim_vr3x_swarm PROPERTIES TIMEOUT 900)
# The baseline: raw fixes shared instead of the filter's estimate.
swarmsat_sim_test(sim_swarm_fixes SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/swarm_fixes.json
  CHECKS "*:exit_code:EQ:0" "*:state_broadcasts:GE:100" "*:state_broadcast_interval_s:LE:30"
  LOG_LINES "SHARE node=petrie seq=[0-9]+ gps_ms=[0-9]+ src=fix")
set_tests_properties(sim_swarm_fixes PROPERTIES TIMEOUT 600)

# Issue 7, relative navigation (short; scenarios/vr3x-chaser.json is the
# 12-hour run): cera, the S-band leader, has GPS for 40 minutes after its
# first fix, then switches it off and keeps its filter with ranges to
# littlefoot and petrie (0.5 m noise, their GPS 10 cm) and the common mode of
# their shared states; its NAV error in littlefoot's truth RTN frame from one
# orbit after the switch (seed 11: R 0.8, T 0.5, N 4.8 m RMS, 3-D 4.9 m RMS,
# worst 6.9 m; below 10 m throughout; 2.8 m of N before main's share-margin
# change moved the share times: the cross-track is the free oscillation the
# filter's velocity at switch-off leaves, a few m either way). The bounds are
# the issue's goal with some room, and 2-3x on the along-track and radial.
# Threads (the same event log as processes, DESIGN.md §5): about a third
# faster on a loaded machine (28 s on an idle one, 64 s against 95 s at load 3).
swarmsat_sim_test(sim_vr3x_chaser SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/vr3x_chaser_short.json ARGS --launch thread
  CHECKS "*:exit_code:EQ:0" "cera:nav_rtn_reports:GE:20" "cera:nav_rtn_r_rms_m:LE:1.5" "cera:nav_rtn_t_rms_m:LE:1.5"
         "cera:nav_rtn_n_rms_m:LE:8" "cera:nav_rtn_rms_m:LE:8" "cera:nav_rtn_max_m:LE:10"
         "cera:nav_rtn_below_10m_after_s:GE:0" "cera:nav_rtn_below_10m_after_s:LE:5700" "cera:ranging_answered:GE:3500"
         "littlefoot:nav_conv_err_rms_m:LE:0.5" "cera:tasks.sband.overruns:EQ:0" "cera:tasks.nav.overruns:EQ:0"
  LOG_LINES "CHASER node=cera event=start gps=off" "NAV node=cera .* src=range"
            "SBAND node=littlefoot leader=60")
set_tests_properties(sim_vr3x_chaser PROPERTIES TIMEOUT 300)

# Radios that hear each other while the others run ahead: every window hears
# the next slot's beacon; strict lockstep must give the very same log.
set(MATES ${CMAKE_CURRENT_SOURCE_DIR}/teammates.json)
swarmsat_sim_test(sim_teammates SCENARIO ${MATES}
  CHECKS "*:radio_rx:GE:27" "*:radio_rx_crc_errors:EQ:0" "*:radio_tx:GE:28" "*:exit_code:EQ:0")
swarmsat_sim_test(sim_teammates_strict_lockstep SCENARIO ${MATES} ARGS --quantum-s 0
  COMPARE_WITH sim_teammates DEPENDS sim_teammates)

# Issue 5, end to end: the power model's battery read through the ADC, the
# power task's low-power entry, a power cut with the log flash mid-operation.
swarmsat_sim_test(sim_power_low SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/power_low.json
  CHECKS "littlefoot:low_power_entries:GE:1" "littlefoot:brown_outs:EQ:0" "littlefoot:boots:EQ:2"
         "littlefoot:exit_code:EQ:0" "littlefoot:clean_shutdown:EQ:ON")
swarmsat_sim_test(sim_power_low_thread SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/power_low.json ARGS --launch thread
  COMPARE_WITH sim_power_low DEPENDS sim_power_low)
