#include "ground/sign.hpp"

#include "firmware/comms/command_frame.hpp"
#include "ground/error.hpp"
#include "ground/sequence_file.hpp"

namespace swarmsat::ground {

SignedFrame sign_command(uint8_t satellite_id, const CommandRequest& cmd, const Key& key,
                         const std::string& seq_file, std::optional<uint32_t> seq) {
  if (key.size() < comms::kCommandMinKeySize) throw InputError(key.source() + ": key too short");
  if (cmd.args.size() > comms::kCommandMaxArgs)
    throw InputError("'" + cmd.text + "': too many argument bytes");
  SignedFrame f;
  f.sequence = take_sequence(seq_file, satellite_id, seq);
  f.bytes.resize(comms::kCommandMaxFrameSize);
  const Result<size_t> n =
      comms::encode_command(satellite_id, cmd.command_id, f.sequence, cmd.args.data(),
                            cmd.args.size(), key.ref(), f.bytes.data(), f.bytes.size());
  if (!n.ok()) throw InputError("'" + cmd.text + "': cannot encode: " + to_string(n.status()));
  f.bytes.resize(n.value());
  return f;
}

}  // namespace swarmsat::ground
