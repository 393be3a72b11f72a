// Trust and validation of weight blobs before they may fly: Ed25519 keys and signatures (libsodium) and
// one function that says yes (with a compiled network ready to swap in) or no (with the reason).
// No DDS: the *_snn components call check_weights() on their validation thread; the CLI signs with it.
//
// Key files are one line of text each:
//   NAME.pub  "snnpilot-ed25519-public <64 hex>"            (give to the components: public_key=NAME.pub)
//   NAME.key  "snnpilot-ed25519-secret <128 hex>"  mode 0600 (keep on the ground station)
// A key id is the first 8 bytes of BLAKE2b-256 of the public key; the blob's signature section carries it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn_control {

using KeyId = std::array<std::uint8_t, 8>;

struct PublicKey {
  std::array<std::uint8_t, 32> bytes{};
  KeyId id{};
};

struct SecretKey {
  std::array<std::uint8_t, 64> bytes{};  // libsodium's seed ‖ public key
  PublicKey public_key;
};

KeyId key_id_of(const std::array<std::uint8_t, 32>& public_key);
std::string to_hex(std::span<const std::uint8_t> bytes);

/// A fresh key pair from the system's random source.
SecretKey generate_key();
/// Writes NAME.key (mode 0600) and NAME.pub; throws Error naming the file.
void save_key_pair(const std::string& base_path, const SecretKey& key);
/// Reads a key file; throws Error naming the file and what is wrong with it.
PublicKey load_public_key(const std::string& path);
SecretKey load_secret_key(const std::string& path);

/// The blob with an Ed25519 signature over snn::signed_bytes(blob) (replacing any). Throws snn::BlobError
/// when the blob's structure cannot be read.
std::vector<std::uint8_t> sign_blob(std::span<const std::uint8_t> blob, const SecretKey& key);

/// Why the blob's signature does not prove `key` signed it, or nullopt when it does.
std::optional<std::string> signature_problem(std::span<const std::uint8_t> blob,
                                             const snn::BlobContents& contents, const PublicKey& key);

/// The verdict on one blob.
struct WeightsVerdict {
  bool ok = false;
  std::string issue;   ///< short code: a snn::BlobIssue name, "wrong_kind", "unsigned", "bad_signature", ...
  std::string reason;  ///< one line with the values and the fix
  std::uint64_t version = 0;
  std::string model_name;
  std::shared_ptr<const snn::CompiledNetwork> network;  ///< compiled, ready for SnnStage::swap (when ok)
};

/// Everything a blob must pass before it may replace `running` (or be the first network, running null):
/// structure, checksum, finite values, the tensors of `kind` and their shapes (equal to the running
/// set's), a version newer than the running one, and an Ed25519 signature by `key` when a key is given.
/// Never throws (except std::bad_alloc). Takes milliseconds for a full merged network: not for the step
/// path.
WeightsVerdict check_weights(std::span<const std::uint8_t> blob, snn::NetworkKind kind,
                             const snn::NetworkParams* running, const PublicKey* key);

}  // namespace snnpilot::snn_control
