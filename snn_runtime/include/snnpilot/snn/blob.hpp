// The `.snnw` parameter blob (docs/architecture.md): the same bytes are a file on disk and the payload of a
// WeightBlob message. Little-endian throughout. Layout (docs/method.md, "The `.snnw` blob", has the
// byte-by-byte table):
//
//   header (64 B) | tensor table (80 B per tensor) | tensor data (float32, each 16-B aligned) |
//   CRC-32 of everything before it (4 B) | optional signature section (80 B)
//
// validate_blob() never throws and never reads out of bounds on any byte string; it lists every problem
// it can name. read_blob() throws BlobError carrying that list.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

namespace blob_format {
inline constexpr std::array<std::uint8_t, 8> kMagic = {'S', 'N', 'N', 'W', 0x0D, 0x0A, 0x1A, 0x0A};
inline constexpr std::uint16_t kFormatVersion = 1;
inline constexpr std::size_t kHeaderSize = 64;
inline constexpr std::size_t kModelNameSize = 32;  ///< NUL-padded, at most 31 bytes of text
inline constexpr std::size_t kTensorEntrySize = 80;
inline constexpr std::size_t kTensorNameSize = 48;  ///< NUL-padded, at most 47 bytes of [A-Za-z0-9_.]
inline constexpr std::size_t kDataAlign = 16;
inline constexpr std::size_t kChecksumSize = 4;
inline constexpr std::size_t kSignatureSectionSize = 80;
inline constexpr std::array<std::uint8_t, 4> kSignatureMagic = {'S', 'S', 'I', 'G'};
inline constexpr std::uint8_t kDtypeFloat32 = 1;
inline constexpr std::uint32_t kMaxTensors = 256;
inline constexpr std::uint32_t kMaxRank = 4;
inline constexpr std::uint64_t kMaxTensorElements = 1ull << 26;  ///< 256 MB of float32
/// The largest blob read or accepted: 64 MiB (the paper's merged network is 0.3 MB; the largest network the
/// trainer's recipe ranges allow, three layers of 1000 with two recurrent, about 20 MB). A larger file is
/// refused without reading past this, whatever it is (a device, a pipe, a sparse file).
inline constexpr std::uint64_t kMaxBlobBytes = 64ull << 20;
}  // namespace blob_format

enum class BlobIssue {
  truncated,               ///< the blob ends before its header / table / checksum
  bad_magic,               ///< not a .snnw blob
  unknown_format_version,  ///< a format this reader does not know
  unknown_model_kind,
  bad_header,        ///< a header field out of range (model name, reserved bytes)
  bad_tensor_table,  ///< a table entry that cannot be a tensor (name, dtype, rank, size)
  truncated_tensor,  ///< tensor data runs past the end of the blob
  bad_layout,        ///< data offsets or body size that disagree with the table
  non_finite,        ///< NaN or Inf in a tensor
  checksum_mismatch,
  bad_signature_section,
  trailing_bytes,     ///< bytes after the checksum that are not a signature section
  missing_tensor,     ///< a tensor the model kind needs is absent
  unexpected_tensor,  ///< a tensor the model kind does not have
  shape_mismatch,     ///< shapes that do not fit the network (or the running one)
  stale_version,      ///< not newer than the running parameter set
  too_large,          ///< larger than kMaxBlobBytes
};

std::string_view to_string(BlobIssue issue);

struct BlobProblem {
  BlobIssue issue;
  std::string message;
};

/// Thrown by read_blob / load_blob_file. what() lists every problem.
class BlobError : public SnnError {
 public:
  BlobError(std::string context, std::vector<BlobProblem> problems);
  const std::vector<BlobProblem>& problems() const { return problems_; }
  bool has(BlobIssue issue) const;

 private:
  std::vector<BlobProblem> problems_;
};

struct BlobTensor {
  std::string name;
  std::vector<std::uint32_t> shape;  ///< [rows, cols] for matrices (row-major data, as PyTorch stores them)
  std::vector<float> data;
  std::size_t offset = 0;  ///< byte offset of the data in the blob
};

/// An Ed25519 signature section (flight/snn_control's weights_check signs and verifies it with libsodium;
/// this module only carries it).
struct BlobSignature {
  static constexpr std::uint16_t kEd25519 = 1;
  std::uint16_t algorithm = kEd25519;
  std::array<std::uint8_t, 8> key_id{};      ///< which key signed (e.g. a prefix of the public key's hash)
  std::array<std::uint8_t, 64> signature{};  ///< over signed_bytes(blob)
};

struct BlobContents {
  std::uint16_t format_version = 0;
  std::uint16_t kind_code = 0;  ///< raw model kind field
  std::optional<NetworkKind> kind;
  std::uint64_t model_version = 0;
  std::string model_name;
  std::vector<BlobTensor> tensors;
  std::uint32_t stored_checksum = 0;
  std::uint32_t computed_checksum = 0;
  std::size_t signed_size = 0;  ///< bytes covered by a signature (through the checksum)
  std::optional<BlobSignature> signature;
  std::size_t size_bytes = 0;
};

struct BlobReport {
  std::vector<BlobProblem> problems;
  /// What could be read (absent when the header is unreadable).
  std::optional<BlobContents> contents;
  /// The network parameters, when the blob is valid.
  std::optional<NetworkParams> params;

  bool ok() const { return problems.empty(); }
  bool has(BlobIssue issue) const;
  std::string summary() const;  ///< one problem per line
};

/// Serialises params (canonical: the same params give the same bytes). Throws ShapeError via
/// params.check() for inconsistent params, SnnError for a name longer than 31 bytes.
std::vector<std::uint8_t> write_blob(const NetworkParams& params,
                                     const std::optional<BlobSignature>& signature = std::nullopt);

/// Low-level writer: any tensors, in the given order, no check against a network (the name must fit the
/// header, tensor names [A-Za-z0-9_.]{1,47}). For exporters and for tests of the validator.
std::vector<std::uint8_t> write_blob_tensors(std::uint16_t kind_code, std::uint64_t model_version,
                                             const std::string& model_name,
                                             const std::vector<BlobTensor>& tensors,
                                             const std::optional<BlobSignature>& signature = std::nullopt);

/// The tensors of params in canonical order (row-major matrices), as written to a blob.
std::vector<BlobTensor> blob_tensors(const NetworkParams& params);

/// Checks everything: structure, checksum, finiteness, the tensors the kind needs and their shapes.
/// With `running`, also that the shapes equal the running network's and the version is newer.
/// Never throws (except std::bad_alloc), on any input.
BlobReport validate_blob(std::span<const std::uint8_t> bytes, const NetworkParams* running = nullptr);

/// validate_blob() and return the params; throws BlobError (context: "blob") when anything is wrong.
NetworkParams read_blob(std::span<const std::uint8_t> bytes, const NetworkParams* running = nullptr);

/// The bytes a signature covers: header, table, data and checksum (everything but the signature section).
/// Throws BlobError if the blob's structure cannot be read.
std::span<const std::uint8_t> signed_bytes(std::span<const std::uint8_t> blob);

/// The blob with its signature section replaced (or added).
std::vector<std::uint8_t> attach_signature(std::span<const std::uint8_t> blob,
                                           const BlobSignature& signature);

/// CRC-32 (ISO-HDLC, as zlib.crc32) of the bytes.
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

/// File helpers; errors name the file.
std::vector<std::uint8_t> read_file_bytes(const std::string& path);
void write_file_bytes(const std::string& path, std::span<const std::uint8_t> bytes);
NetworkParams load_blob_file(const std::string& path);
void save_blob_file(const std::string& path, const NetworkParams& params);

}  // namespace snnpilot::snn
