#include "snnpilot/snn_control/weights_check.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"

namespace snnpilot::snn_control {

namespace {

constexpr const char* kPublicTag = "snnpilot-ed25519-public";
constexpr const char* kSecretTag = "snnpilot-ed25519-secret";

void ensure_sodium() {
  if (sodium_init() < 0) throw Error("libsodium failed to initialise (sodium_init)");
}

template <std::size_t N>
std::array<std::uint8_t, N> read_key_line(const std::string& path, const char* tag) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error("cannot open key file `" + path + "`: it does not exist");
  files::check_input_file(path, files::kMaxKeyBytes, "a key file");
  std::ifstream f(path);
  if (!f) throw Error("cannot open key file `" + path + "`: not readable");
  std::string t, hex;
  f >> t >> hex;
  if (t.starts_with("\xEF\xBB\xBF")) t.erase(0, 3);  // a UTF-8 byte-order mark, as the CSV reader drops it
  if (t != tag)
    throw Error("key file `" + path + "` does not start with `" + tag + "` (found `" + t.substr(0, 40) +
                "`); " + (std::string(tag) == kPublicTag ? "give the .pub file" : "give the .key file"));
  std::array<std::uint8_t, N> out{};
  std::size_t len = 0;
  if (hex.size() != 2 * N ||
      sodium_hex2bin(out.data(), N, hex.data(), hex.size(), nullptr, &len, nullptr) != 0 || len != N)
    throw Error("key file `" + path + "`: expected " + std::to_string(2 * N) + " hex digits after `" + tag +
                "`, found " + std::to_string(hex.size()) + " characters");
  return out;
}

}  // namespace

KeyId key_id_of(const std::array<std::uint8_t, 32>& pk) {
  ensure_sodium();
  std::array<std::uint8_t, 32> h{};
  crypto_generichash(h.data(), h.size(), pk.data(), pk.size(), nullptr, 0);
  KeyId id{};
  std::copy_n(h.begin(), id.size(), id.begin());
  return id;
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (auto b : bytes) {
    s += d[b >> 4];
    s += d[b & 15];
  }
  return s;
}

SecretKey generate_key() {
  ensure_sodium();
  SecretKey k;
  crypto_sign_keypair(k.public_key.bytes.data(), k.bytes.data());
  k.public_key.id = key_id_of(k.public_key.bytes);
  return k;
}

void save_key_pair(const std::string& base, const SecretKey& key) {
  const std::string sk_path = base + ".key", pk_path = base + ".pub";
  // The secret is never readable by others, not even while it is written.
  files::write_file_atomically(sk_path, std::string(kSecretTag) + " " + to_hex(key.bytes) + "\n", 0600);
  files::write_file_atomically(pk_path, std::string(kPublicTag) + " " + to_hex(key.public_key.bytes) + "\n");
}

PublicKey load_public_key(const std::string& path) {
  PublicKey k;
  k.bytes = read_key_line<32>(path, kPublicTag);
  k.id = key_id_of(k.bytes);
  return k;
}

SecretKey load_secret_key(const std::string& path) {
  SecretKey k;
  k.bytes = read_key_line<64>(path, kSecretTag);
  std::copy_n(k.bytes.begin() + 32, 32, k.public_key.bytes.begin());  // libsodium: sk = seed ‖ pk
  k.public_key.id = key_id_of(k.public_key.bytes);
  return k;
}

std::vector<std::uint8_t> sign_blob(std::span<const std::uint8_t> blob, const SecretKey& key) {
  ensure_sodium();
  const auto msg = snn::signed_bytes(blob);
  snn::BlobSignature sig;
  sig.algorithm = snn::BlobSignature::kEd25519;
  sig.key_id = key.public_key.id;
  crypto_sign_detached(sig.signature.data(), nullptr, msg.data(), msg.size(), key.bytes.data());
  return snn::attach_signature(blob, sig);
}

std::optional<std::string> signature_problem(std::span<const std::uint8_t> blob, const snn::BlobContents& c,
                                             const PublicKey& key) {
  ensure_sodium();
  if (!c.signature)
    return "the blob is unsigned, but this component requires a signature by key " + to_hex(key.id) +
           "; sign it with the secret key that goes with it";
  const auto& s = *c.signature;
  if (s.algorithm != snn::BlobSignature::kEd25519)
    return "signature algorithm " + std::to_string(s.algorithm) + " is not Ed25519 (1)";
  if (s.key_id != key.id)
    return "signed by key " + to_hex(s.key_id) + ", but the configured public key is " + to_hex(key.id) +
           "; sign with the matching .key or configure its .pub";
  if (c.signed_size > blob.size()) return "signature section past the end of the blob";
  if (crypto_sign_verify_detached(s.signature.data(), blob.data(), c.signed_size, key.bytes.data()) != 0)
    return "Ed25519 signature does not verify with key " + to_hex(key.id) +
           " (the blob was changed after signing, or signed with another key of the same id)";
  return std::nullopt;
}

WeightsVerdict check_weights(std::span<const std::uint8_t> blob, snn::NetworkKind kind,
                             const snn::NetworkParams* running, const PublicKey* key) {
  WeightsVerdict v;
  // Wrong kind first: against a running network of another kind every tensor would also mismatch.
  const snn::NetworkParams* against = running && running->kind == kind ? running : nullptr;
  snn::BlobReport r = snn::validate_blob(blob, against);
  if (r.contents) {
    v.version = r.contents->model_version;
    v.model_name = r.contents->model_name;
    if (r.contents->kind && *r.contents->kind != kind) {
      v.issue = "wrong_kind";
      v.reason = "blob \"" + v.model_name + "\" v" + std::to_string(v.version) + " holds the " +
                 std::string(snn::to_string(*r.contents->kind)) + " network; this component runs the " +
                 std::string(snn::to_string(kind)) +
                 " one (publish it to the right component's weights topic)";
      return v;
    }
  }
  if (!r.ok() || !r.params) {
    v.issue = r.problems.empty() ? "invalid" : std::string(snn::to_string(r.problems.front().issue));
    std::string all;
    for (const auto& p : r.problems) all += (all.empty() ? "" : "; ") + p.message;
    v.reason = "blob v" + std::to_string(v.version) + " rejected (" + v.issue + "): " + all;
    return v;
  }
  if (key) {
    if (auto why = signature_problem(blob, *r.contents, *key)) {
      v.issue = r.contents->signature ? "bad_signature" : "unsigned";
      v.reason = "blob v" + std::to_string(v.version) + " rejected (" + v.issue + "): " + *why;
      return v;
    }
  }
  try {
    v.network = snn::CompiledNetwork::compile(std::move(*r.params));
  } catch (const std::exception& e) {
    v.issue = "compile";
    v.reason = "blob v" + std::to_string(v.version) + " rejected: " + e.what();
    return v;
  }
  v.ok = true;
  return v;
}

}  // namespace snnpilot::snn_control
