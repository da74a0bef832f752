meta:
  id: vr3x_beacon
  title: V-R3x / swarmsat UHF beacon (45 bytes)
  file-extension: bin
  endian: be
  bit-endian: be
doc: |
  The 45-byte UHF beacon of swarmsat, byte-compatible with the beacon the
  V-R3x satellites flew (RadioHead header, body, a rotating 9-byte summary
  chosen by a selector byte, and an XOR check byte). All multi-byte fields
  are big-endian and unsigned; bit fields are listed most significant bit
  first.

  docs/formats/beacon.md is the schema. The `seq` entries below are the raw
  wire fields under the schema's names; engineering values (the "scaling"
  column) are the instances named `<field>_value`. tests/ground/test_ground_ksy.cpp
  checks this file against the code's field tables (comms::kBeaconFields and
  the summary tables in firmware/comms/beacon.hpp): same ids, same order,
  same sizes in bits, and one switch case per selector the code knows.

  The check byte is the XOR of bytes 4..43 (the header is not covered);
  a selector not listed leaves `summary` as its nine raw bytes.
doc-ref: docs/formats/beacon.md
seq:
  # Header (RadioHead), bytes 0..3
  - id: destination
    type: u1
    doc: 0xFF = broadcast
  - id: satellite_id
    type: u1
    doc: V-R3x 0x3A littlefoot, 0x3B petrie, 0x3C cera
  - id: packet_id
    type: u1
    doc: running counter, wraps
  - id: header_flags
    type: u1
  # Body, bytes 4..44
  - id: boot_count
    type: u1
  - id: time_ms
    type: b40
    doc: spacecraft time, ms (u40)
  - id: vbus_resets
    type: u1
  - id: state_errors
    type: u1
  - id: time_rollovers
    type: u1
  - id: timeouts
    type: u1
  - id: gs_messages_received
    type: u1
  - id: solar_current_ma
    type: u1
    doc: raw; 2 mA per count (solar_current_ma_value)
  - id: err_discovery
    type: b4
  - id: err_crosslink
    type: b4
  - id: err_idle
    type: b4
  - id: err_beacon
    type: b4
  - id: err_radiation
    type: b4
  - id: err_downlink
    type: b4
  - id: ranging_errors
    type: b4
  - id: flags2_reserved
    type: b3
  - id: gps_fix
    type: b1
  - id: phase
    type: b3
    enum: mission_phase
  - id: low_battery_timeout
    type: b1
  - id: mesh_leader
    type: b1
  - id: gps_on
    type: b1
  - id: solar_charging
    type: b1
  - id: low_battery
    type: b1
  - id: gyro_x_dps
    type: u1
    doc: raw; (raw - 128) * 0.234375 deg/s (gyro_x_dps_value)
  - id: gyro_y_dps
    type: u1
  - id: gyro_z_dps
    type: u1
  - id: battery_percent
    type: u1
  - id: radiation_file
    type: u2
  - id: range_file
    type: u2
  - id: gps_file
    type: u2
  - id: summary_selector
    type: u1
  - id: summary
    size: 9
    type:
      switch-on: summary_selector
      cases:
        0x52: radiation_summary
        0x3a: range_summary
        0x3b: range_summary
        0x3c: range_summary
        0xfa: crosslink_summary
        0xfb: crosslink_summary
        0xfc: crosslink_summary
        0xa8: gps_summary
        0x48: health_summary
        0x43: commands_summary
        0x4e: nav_summary
  - id: last_gs_rssi_dbm
    type: u1
    doc: raw; raw - 137 dBm (last_gs_rssi_dbm_value)
  - id: downlink_count
    type: u1
  - id: crc_errors
    type: u1
  - id: check
    type: u1
    doc: XOR of bytes 4..43
instances:
  solar_current_ma_value:
    value: solar_current_ma * 2
    doc: mA; meaningful only when solar_charging
  gyro_x_dps_value:
    value: (gyro_x_dps - 128) * 0.234375
  gyro_y_dps_value:
    value: (gyro_y_dps - 128) * 0.234375
  gyro_z_dps_value:
    value: (gyro_z_dps - 128) * 0.234375
  last_gs_rssi_dbm_value:
    value: last_gs_rssi_dbm - 137
  summary_peer:
    value: 'summary_selector >= 0xfa ? (summary_selector & 0x0f) | 0x30 : summary_selector'
    doc: the other satellite of a range (0x3A..0x3C) or crosslink (0xFA..0xFC) summary
enums:
  mission_phase:
    0: init
    1: cruise
    2: late
    3: experimental
    6: shutdown
types:
  radiation_summary:
    doc: selector 0x52 ('R')
    seq:
      - id: dosimeter1_v
        type: b24
      - id: temperature_c
        type: b24
      - id: dosimeter2_v
        type: b24
    instances:
      dosimeter1_v_value:
        value: 2.5 - dosimeter1_v * 1.49012e-7
      temperature_c_value:
        value: -(129.00 - temperature_c * 1.49012e-7 * 1000) * 0.403 + 25
      dosimeter2_v_value:
        value: 2.5 - dosimeter2_v * 1.49012e-7
  range_summary:
    doc: selector 0x3A..0x3C, ranging with that satellite
    seq:
      - id: good_exchanges
        type: u2
      - id: bad_exchanges
        type: u1
      - id: last_range_raw
        type: b24
      - id: freq_error_raw
        type: b24
  crosslink_summary:
    doc: selector 0xFA..0xFC, crosslink with (selector & 0x0F) | 0x30
    seq:
      - id: good_uhf
        type: u1
      - id: good_sband
        type: u1
      - id: last_time_ms
        type: b40
      - id: uhf_rssi_dbm
        type: u1
      - id: sband_rssi_dbm
        type: u1
    instances:
      uhf_rssi_dbm_value:
        value: uhf_rssi_dbm - 137
      sband_rssi_dbm_value:
        value: -sband_rssi_dbm / 2.0
  gps_summary:
    doc: selector 0xA8
    seq:
      - id: time_of_week_s
        type: b24
      - id: ecef_x_km
        type: u2
      - id: ecef_y_km
        type: u2
      - id: ecef_z_km
        type: u2
    instances:
      ecef_x_km_value:
        value: (ecef_x_km - 32768) * 8000.0 / 32768
      ecef_y_km_value:
        value: (ecef_y_km - 32768) * 8000.0 / 32768
      ecef_z_km_value:
        value: (ecef_z_km - 32768) * 8000.0 / 32768
  health_summary:
    doc: selector 0x48 ('H'), ours
    seq:
      - id: overruns
        type: u2
      - id: cpu_permille
        type: u2
      - id: worst_run_us
        type: b24
      - id: reset_cause
        type: u1
      - id: mode
        type: u1
  nav_summary:
    doc: selector 0x4E ('N'), ours; the on-board orbit filter
    seq:
      - id: status
        type: u1
      - id: fixes
        type: u2
      - id: pos_sigma_dm
        type: u2
      - id: vel_sigma_mm_s
        type: u2
      - id: age_s
        type: u1
      - id: rejected
        type: u1
  commands_summary:
    doc: selector 0x43 ('C'), ours; counts since boot by rejection reason
    seq:
      - id: malformed
        type: u1
      - id: wrong_satellite
        type: u1
      - id: bad_tag
        type: u1
      - id: replay
        type: u1
      - id: unknown_command
        type: u1
      - id: bad_length
        type: u1
      - id: out_of_bounds
        type: u1
      - id: storage_error
        type: u1
      - id: accepted
        type: u1
