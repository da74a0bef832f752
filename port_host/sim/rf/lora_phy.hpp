// LoRa physical-layer reception model (issue 4, item 2): SX1276 sensitivity
// per SF/BW, demodulation SNR limit per SF, and a smooth packet error
// probability from the margin above the limit. Deterministic: the random
// draw is the caller's uniform number. docs/rf-channel.md.
#pragma once
#include <cstddef>
#include <optional>

namespace swarmsat::sim::rf {

// SX1276 sensitivity, dBm (hardware-facts.md §3.4: SX1276 DS Rev 7, band 1
// HF) for SF7..SF12 at 125/250/500 kHz, plus the SF6 values flagged [ds?]
// there (−118/−115/−111). nullopt for any other SF or bandwidth (the
// bandwidth must be within 1 Hz of 125e3, 250e3 or 500e3).
std::optional<double> sx1276_sensitivity_dbm(int spreading_factor, double bandwidth_hz);

// SX1280 LoRa sensitivity, dBm (hardware-facts §1.8, docs/rf-channel.md):
// SF5..SF8 from the ExpressLRS points at 812.5 kHz (−105, −108, −112, −115),
// moved by 10·log10(BW / 812.5 kHz) for the other bandwidths; SF9..SF12 from
// −174 + 10·log10(BW) + 10 dB (noise figure) + the SF's SNR limit (SF12 at
// 203 kHz: −130.9, the datasheet's "down to −132"). nullopt unless SF is
// 5..12 and the bandwidth is within 1 Hz of 203.125, 406.25, 812.5 or 1625 kHz.
std::optional<double> sx1280_sensitivity_dbm(int spreading_factor, double bandwidth_hz);

// Demodulator SNR limit: −7.5 dB at SF7 down to −20 dB at SF12 in 2.5 dB
// steps, extended the same way to SF5 (−2.5) and SF6 (−5) (hardware-facts
// §1.8, the SX1280 uses the same limits). Valid for SF 5..12.
double lora_snr_limit_db(int spreading_factor);

// The packet error curve. For a packet of `ref_bytes` the error probability
// is a logistic in the margin m (dB) above the limit:
//   PER_ref(m) = 1 / (1 + exp(m / scale_db))
// which is 50 % at the limit and, with scale 0.25 dB, goes from 90 % to 10 %
// over ≈1.1 dB (−0.55 .. +0.55 dB). A packet of L bytes treats the reference
// packet's survival as independent chunks:
//   PER(m, L) = 1 − (1 − PER_ref(m))^(L / ref_bytes),   L >= 1.
struct PerModel {
  double scale_db = 0.25;
  double ref_bytes = 32.0;
};

double lora_packet_error_probability(double margin_db, size_t payload_bytes, const PerModel& m = {});

// The demodulation margin the curve is evaluated at: SNR above the SF's
// limit, and, when the SX1276 table has this SF/BW, also received power above
// the tabulated sensitivity; the smaller of the two (the table includes the
// chip's real noise figure; the SNR term covers other receivers and external
// noise).
double lora_margin_db(int spreading_factor, double bandwidth_hz, double rssi_dbm, double snr_db);
// The same against a given sensitivity (none: the SNR term alone).
double lora_margin_db(int spreading_factor, double rssi_dbm, double snr_db, std::optional<double> sensitivity_dbm);

// True when the packet survives: u (uniform in [0,1)) >= PER.
inline bool lora_packet_survives(double per, double u) { return u >= per; }

}  // namespace swarmsat::sim::rf
