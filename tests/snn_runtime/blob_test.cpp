// The .snnw blob: round trip, byte layout, every validation error by name, and a fuzz test over
// mutated blobs (never crashes; every mutation of the checksummed bytes is caught).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "helpers.hpp"
#include "scratch.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/filter.hpp"

namespace snnpilot::snn {
namespace {

using test::tuned_params;
using Bytes = std::vector<std::uint8_t>;

std::uint32_t u32_at(const Bytes& b, std::size_t at) {
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (std::uint32_t(b[at + 3]) << 24);
}
void set_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
}
// Recomputes the checksum after a deliberate edit, so the test reaches the check behind it.
void fix_checksum(Bytes& b) {
  const std::size_t cp = 64 + (b[24] | (b[25] << 8) | (b[26] << 16) | (std::size_t(b[27]) << 24));
  set_u32(b, cp, crc32({b.data(), cp}));
}
// Table entry of a tensor by name.
std::size_t entry_of(const Bytes& b, const std::string& name) {
  const std::uint32_t count = u32_at(b, 12);
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::size_t e = 64 + 80 * k;
    if (std::strncmp(reinterpret_cast<const char*>(&b[e]), name.c_str(), 48) == 0) return e;
  }
  ADD_FAILURE() << "no tensor " << name;
  return 0;
}

NetworkParams small_params() {
  return tuned_params(NetworkKind::controller);
}

TEST(Blob, RoundTripIsExactAndCanonical) {
  // GIVEN merged parameters with a name and a version
  NetworkParams p = tuned_params(NetworkKind::merged);
  p.name = "merged-test";
  p.version = 1234567890123ull;
  // WHEN written and read back
  const Bytes bytes = write_blob(p);
  const NetworkParams q = read_blob(bytes);
  // THEN every tensor is bit-identical, metadata survives, and writing again gives the same bytes
  EXPECT_EQ(q.kind, NetworkKind::merged);
  EXPECT_EQ(q.name, "merged-test");
  EXPECT_EQ(q.version, 1234567890123ull);
  ASSERT_EQ(q.layers.size(), 3u);
  for (std::size_t l = 0; l < 3; ++l) {
    EXPECT_EQ(q.layers[l].w_ff, p.layers[l].w_ff);
    EXPECT_EQ(q.layers[l].w_in, p.layers[l].w_in);
    EXPECT_EQ(q.layers[l].w_rec, p.layers[l].w_rec);
    EXPECT_EQ(q.layers[l].leak_v, p.layers[l].leak_v);
    EXPECT_EQ(q.layers[l].integrator, p.layers[l].integrator);
  }
  EXPECT_EQ(q.readout.w, p.readout.w);
  EXPECT_EQ(q.input_scale, p.input_scale);
  EXPECT_EQ(write_blob(q), bytes);
}

TEST(Blob, TheEstimatorsDirectInputIsOptionalButMustFitWhereItIs) {
  // GIVEN an estimator without est.l2.w_in, the same with the attitude filter (which adds it), and one
  // whose w_in reads all 9 merged inputs instead of the 6 IMU columns
  NetworkParams plain = tuned_params(NetworkKind::estimator);
  NetworkParams filtered = plain;
  add_attitude_filter(filtered, {.pairs_per_axis = 2});
  NetworkParams wide = filtered;
  wide.layers[1].w_in = Matrix::Zero(wide.layers[1].size(), 9);
  // THEN both read back as written, and the wide one is refused naming the tensor and its shape
  EXPECT_EQ(read_blob(write_blob(plain)).layers[1].w_in.size(), 0);
  const NetworkParams back = read_blob(write_blob(filtered));
  EXPECT_EQ(back.layers[1].w_in, filtered.layers[1].w_in);
  EXPECT_EQ(back.layers[1].w_in.cols(), 6);
  try {
    wide.check();
    FAIL() << "a 9-column est.l2.w_in passed";
  } catch (const ShapeError& e) {
    EXPECT_NE(std::string(e.what()).find("est.l2.w_in"), std::string::npos) << e.what();
  }
}

TEST(Blob, HeaderAndTableFollowTheDocumentedLayout) {
  // GIVEN a controller blob
  const NetworkParams p = small_params();
  const Bytes b = write_blob(p);
  // WHEN its bytes are read by offset (docs/method.md, "The `.snnw` blob")
  // THEN magic, version, kind, count, model version, body size, name, table and CRC are where documented
  EXPECT_EQ(std::memcmp(b.data(), "SNNW\r\n\x1a\n", 8), 0);
  EXPECT_EQ(b[8] | (b[9] << 8), 1);
  EXPECT_EQ(b[10] | (b[11] << 8), 2);  // controller
  EXPECT_EQ(u32_at(b, 12), 9u);        // scales 2 + (w_ff, w_rec, 4 vectors) + readout
  EXPECT_EQ(u32_at(b, 16), p.version);
  const std::size_t body = u32_at(b, 24);
  EXPECT_EQ(b.size(), 64 + body + 4);
  EXPECT_STREQ(reinterpret_cast<const char*>(&b[32]), "controller");
  const std::size_t e = entry_of(b, "ctrl.l1.w_ff");
  EXPECT_EQ(b[e + 48], 1);  // float32
  EXPECT_EQ(b[e + 49], 2);  // rank 2
  EXPECT_EQ(u32_at(b, e + 52), 130u);
  EXPECT_EQ(u32_at(b, e + 56), 8u);
  const std::size_t off = u32_at(b, e + 72);
  EXPECT_EQ(off % 16, 0u);
  // row-major: element [1, 0] follows the 8 elements of row 0
  EXPECT_EQ(std::bit_cast<float>(u32_at(b, off + 4 * 8)), p.layers[0].w_ff(1, 0));
  EXPECT_EQ(u32_at(b, 64 + body), crc32({b.data(), 64 + body}));
}

TEST(Blob, BadMagicIsNamed) {
  // GIVEN a text file  WHEN validated  THEN "bad magic" and no crash
  const std::string text = "gyro.x,gyro.y,gyro.z\n1,2,3\n";
  const BlobReport r = validate_blob({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.has(BlobIssue::bad_magic)) << r.summary();
  EXPECT_NE(r.summary().find("not an snnpilot parameter blob"), std::string::npos);
}

TEST(Blob, UnknownFormatVersionIsNamed) {
  Bytes b = write_blob(small_params());
  b[8] = 7;  // GIVEN format version 7
  const BlobReport r = validate_blob(b);
  EXPECT_TRUE(r.has(BlobIssue::unknown_format_version)) << r.summary();
  EXPECT_NE(r.summary().find("format version 7"), std::string::npos) << r.summary();
}

TEST(Blob, TruncatedTensorIsNamed) {
  // GIVEN a blob cut in the middle of the recurrent weights
  const Bytes full = write_blob(small_params());
  const std::size_t e = entry_of(full, "ctrl.l1.w_rec");
  const std::size_t cut = u32_at(full, e + 72) + 100;
  const Bytes b(full.begin(), full.begin() + static_cast<long>(cut));
  // WHEN validated  THEN the tensor and the byte ranges are named
  const BlobReport r = validate_blob(b);
  EXPECT_TRUE(r.has(BlobIssue::truncated_tensor)) << r.summary();
  EXPECT_NE(r.summary().find("`ctrl.l1.w_rec`"), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("blob ends at " + std::to_string(cut)), std::string::npos) << r.summary();
}

TEST(Blob, ShapeMismatchWithTheNetworkIsNamed) {
  // GIVEN a structurally sound estimator blob whose est.l2.w_ff is 150×100 although est.l1 has 150 neurons
  auto tensors = blob_tensors(tuned_params(NetworkKind::estimator));
  for (auto& t : tensors) {
    if (t.name == "est.l2.w_ff") {
      t.shape = {150, 100};
      t.data.resize(150 * 100);
    }
  }
  const Bytes b = write_blob_tensors(1, 3, "estimator", tensors);
  // WHEN validated
  const BlobReport r = validate_blob(b);
  // THEN it is a shape mismatch naming the tensor, both shapes and the fix
  ASSERT_EQ(r.problems.size(), 1u) << r.summary();
  EXPECT_EQ(r.problems[0].issue, BlobIssue::shape_mismatch);
  EXPECT_NE(r.summary().find("`est.l2.w_ff` is 150×100 but the network expects 150×150"), std::string::npos)
      << r.summary();
  EXPECT_NE(r.summary().find("re-create the blob from a network of its kind"), std::string::npos)
      << r.summary();
}

TEST(Blob, MissingAndUnexpectedTensorsAreNamed) {
  // GIVEN a controller blob without its recurrent weights and with an extra tensor
  auto tensors = blob_tensors(small_params());
  std::erase_if(tensors, [](const BlobTensor& t) { return t.name == "ctrl.l1.w_rec"; });
  tensors.push_back({"ctrl.l1.bias", {130}, std::vector<float>(130, 0.0f), 0});
  // WHEN validated  THEN both are reported by name
  const BlobReport r = validate_blob(write_blob_tensors(2, 1, "controller", tensors));
  EXPECT_TRUE(r.has(BlobIssue::missing_tensor)) << r.summary();
  EXPECT_TRUE(r.has(BlobIssue::unexpected_tensor)) << r.summary();
  EXPECT_NE(r.summary().find("`ctrl.l1.w_rec` is missing"), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("`ctrl.l1.bias`"), std::string::npos) << r.summary();
  // AND an unknown model kind is named
  EXPECT_TRUE(validate_blob(write_blob_tensors(9, 1, "x", tensors)).has(BlobIssue::unknown_model_kind));
}

TEST(Blob, ShapeMismatchAgainstTheRunningNetworkIsNamed) {
  // GIVEN a running full controller and a consistent but pruned-size controller blob
  NetworkParams running = small_params();
  NetworkParams smaller = running;
  smaller.version = running.version + 1;
  smaller.layers[0].w_ff.conservativeResize(100, 8);
  smaller.layers[0].w_rec.conservativeResize(100, 100);
  for (Vector* v : {&smaller.layers[0].leak_i, &smaller.layers[0].leak_v, &smaller.layers[0].threshold,
                    &smaller.layers[0].integrator})
    v->conservativeResize(100);
  smaller.readout.w.conservativeResize(3, 100);
  const Bytes b = write_blob(smaller);
  // WHEN validated on its own it is fine; against the running network it is a shape mismatch
  EXPECT_TRUE(validate_blob(b).ok()) << validate_blob(b).summary();
  const BlobReport r = validate_blob(b, &running);
  EXPECT_TRUE(r.has(BlobIssue::shape_mismatch)) << r.summary();
  EXPECT_NE(r.summary().find("ctrl.l1.w_ff` is 100×8 but the network expects 130×8"), std::string::npos)
      << r.summary();
}

TEST(Blob, NonFiniteValuesAreNamedWithTheirPosition) {
  // GIVEN a blob with a NaN in ctrl.l1.w_rec[2, 5], checksum fixed so only the NaN is wrong
  Bytes b = write_blob(small_params());
  const std::size_t e = entry_of(b, "ctrl.l1.w_rec");
  set_u32(b, u32_at(b, e + 72) + 4 * (2 * 130 + 5), std::bit_cast<std::uint32_t>(std::nanf("")));
  fix_checksum(b);
  // WHEN validated  THEN the problem is non_finite and names the tensor and index
  const BlobReport r = validate_blob(b);
  ASSERT_EQ(r.problems.size(), 1u) << r.summary();
  EXPECT_EQ(r.problems[0].issue, BlobIssue::non_finite);
  EXPECT_NE(r.summary().find("`ctrl.l1.w_rec`"), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("NaN at [2, 5]"), std::string::npos) << r.summary();
}

TEST(Blob, ChecksumMismatchIsNamed) {
  // GIVEN a blob with one weight bit flipped
  Bytes b = write_blob(small_params());
  b[b.size() / 2] ^= 0x10;
  // WHEN validated  THEN the stored and computed CRC are both in the message, read_blob throws
  const BlobReport r = validate_blob(b);
  ASSERT_TRUE(r.has(BlobIssue::checksum_mismatch)) << r.summary();
  EXPECT_NE(r.summary().find("stored CRC-32 0x"), std::string::npos);
  try {
    read_blob(b);
    FAIL();
  } catch (const BlobError& err) {
    EXPECT_TRUE(err.has(BlobIssue::checksum_mismatch));
  }
}

TEST(Blob, StaleVersionIsRejectedAgainstTheRunningNetwork) {
  // GIVEN a running set at version 5 and a blob of the same shapes at version 5
  NetworkParams running = small_params();
  running.version = 5;
  // WHEN validated against it  THEN stale_version; version 6 passes
  EXPECT_TRUE(validate_blob(write_blob(running), &running).has(BlobIssue::stale_version));
  NetworkParams newer = running;
  newer.version = 6;
  EXPECT_TRUE(validate_blob(write_blob(newer), &running).ok());
}

TEST(Blob, SignatureSectionIsCarriedAndExcludedFromTheSignedBytes) {
  // GIVEN an unsigned blob and a (fake) Ed25519 signature
  const Bytes plain = write_blob(small_params());
  BlobSignature sig;
  for (std::size_t k = 0; k < 64; ++k) sig.signature[k] = static_cast<std::uint8_t>(k * 7 + 1);
  sig.key_id = {1, 2, 3, 4, 5, 6, 7, 8};
  // WHEN it is attached
  const Bytes signed_blob = attach_signature(plain, sig);
  // THEN the blob is still valid, returns the signature, and the signed bytes are the unsigned blob
  const BlobReport r = validate_blob(signed_blob);
  ASSERT_TRUE(r.ok()) << r.summary();
  ASSERT_TRUE(r.contents->signature.has_value());
  EXPECT_EQ(r.contents->signature->signature, sig.signature);
  EXPECT_EQ(r.contents->signature->key_id, sig.key_id);
  const auto covered = signed_bytes(signed_blob);
  EXPECT_EQ(Bytes(covered.begin(), covered.end()), plain);
  EXPECT_EQ(write_blob(small_params(), sig), signed_blob);
  // AND garbage after the checksum is reported, as is an unknown signature algorithm
  Bytes junk = plain;
  junk.push_back(0);
  EXPECT_TRUE(validate_blob(junk).has(BlobIssue::trailing_bytes));
  Bytes alg = signed_blob;
  alg[plain.size() + 4] = 9;
  EXPECT_TRUE(validate_blob(alg).has(BlobIssue::bad_signature_section));
}

TEST(Blob, FuzzedBlobsNeverCrashAndCorruptionIsAlwaysCaught) {
  // GIVEN a valid signed estimator blob
  NetworkParams p = tuned_params(NetworkKind::estimator);
  BlobSignature sig;
  const Bytes good = write_blob(p, sig);
  const std::size_t covered = good.size() - blob_format::kSignatureSectionSize;
  Rng rng(2024);
  int rejected = 0, accepted = 0;
  for (int it = 0; it < 3000; ++it) {
    Bytes b = good;
    bool touched_covered = false;
    const int kind = static_cast<int>(rng.next() % 6);
    // WHEN it is mutated: bit flips, random bytes, truncation, extension, header fields, or pure noise
    if (kind == 0 || kind == 1) {
      const int n = 1 + static_cast<int>(rng.next() % 8);
      for (int k = 0; k < n; ++k) {
        const std::size_t at = rng.next() % b.size();
        const std::uint8_t old = b[at];
        b[at] = kind == 0 ? static_cast<std::uint8_t>(b[at] ^ (1u << (rng.next() % 8)))
                          : static_cast<std::uint8_t>(rng.next());
        touched_covered = touched_covered || (at < covered && b[at] != old);
      }
    } else if (kind == 2) {
      b.resize(rng.next() % b.size());
      touched_covered = true;
    } else if (kind == 3) {
      const int n = 1 + static_cast<int>(rng.next() % 200);
      for (int k = 0; k < n; ++k) b.push_back(static_cast<std::uint8_t>(rng.next()));
    } else if (kind == 4) {
      // a header field (count, version, body size, ...) or a table entry set to an extreme
      const std::size_t at = 8 + 4 * (rng.next() % 60);
      const std::uint32_t vals[] = {0u, 1u, 0xFFFFFFFFu, 0x7FFFFFFFu, 256u, 257u, 150u, 16u};
      const std::uint32_t old = u32_at(b, at);
      set_u32(b, at, vals[rng.next() % 8]);
      touched_covered = u32_at(b, at) != old;
    } else {
      b.resize(rng.next() % 4096);
      for (auto& x : b) x = static_cast<std::uint8_t>(rng.next());
      if (b.size() >= 8 && rng.next() % 2) std::memcpy(b.data(), blob_format::kMagic.data(), 8);
      touched_covered = true;
    }
    const BlobReport r = validate_blob(b);
    // THEN validation returns (never crashes), and any change to the checksummed bytes is rejected
    if (r.ok()) {
      ++accepted;
      ASSERT_FALSE(touched_covered) << "iteration " << it << " (mutation " << kind
                                    << ") accepted a corrupted blob";
      ASSERT_TRUE(r.params.has_value());
      // an accepted blob runs and gives finite outputs
      auto net = CompiledNetwork::compile(*r.params);
      NetworkState st = net->make_state();
      Vector in = Vector::Ones(6), y(2);
      net->step_event(st, test::in_span(in), test::out_span(y));
      ASSERT_TRUE(y.allFinite());
    } else {
      ++rejected;
      ASSERT_FALSE(r.problems.front().message.empty());
      ASSERT_FALSE(r.params.has_value());
    }
  }
  EXPECT_GT(rejected, 2500);
  RecordProperty("accepted", accepted);
}

TEST(Blob, FilesAreWrittenAndErrorsNameTheFile) {
  // GIVEN a temporary directory
  const auto dir = snnpilot::test::scratch_dir("blob");
  const std::string good = (dir / "c.snnw").string(), bad = (dir / "bad.snnw").string();
  // WHEN a blob is saved and loaded, and a corrupted copy is loaded
  save_blob_file(good, small_params());
  EXPECT_EQ(load_blob_file(good).layers[0].w_rec, small_params().layers[0].w_rec);
  Bytes b = read_file_bytes(good);
  b[200] ^= 1;
  write_file_bytes(bad, b);
  // THEN the error names the file and the problem
  try {
    load_blob_file(bad);
    FAIL();
  } catch (const BlobError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    EXPECT_TRUE(e.has(BlobIssue::checksum_mismatch));
  }
  EXPECT_THROW(load_blob_file((dir / "missing.snnw").string()), SnnError);
  std::filesystem::remove_all(dir);
}

TEST(Blob, NothingLargerThanABlobMayBeIsRead) {
  // GIVEN a sparse file one byte over the cap, a device that never ends and a directory
  const auto dir = snnpilot::test::scratch_dir("big");
  const std::string big = (dir / "big.snnw").string();
  write_file_bytes(big, write_blob(small_params()));
  std::filesystem::resize_file(big, blob_format::kMaxBlobBytes + 1);
  // WHEN they are read THEN the sparse file is refused by its size unread, with the cap named, the device
  // as no regular file, and a directory as a directory; each message names the path
  const std::pair<std::string, std::string> refused[] = {
      {big, "64 MiB"}, {"/dev/zero", "not a regular file"}, {dir.string(), "is a directory, not a blob"}};
  for (const auto& [path, why] : refused) {
    try {
      read_file_bytes(path);
      ADD_FAILURE() << path << " was read";
    } catch (const SnnError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
  // AND a blob over the cap that arrives in memory (a message) is rejected as too large, unparsed
  Bytes b = write_blob(small_params());
  b.resize(blob_format::kMaxBlobBytes + 1);
  const BlobReport r = validate_blob(b);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0].issue, BlobIssue::too_large);
  EXPECT_FALSE(r.contents.has_value());
  // AND a file of exactly the cap is read whole (and found to be no blob only then: its tail is zeros)
  std::filesystem::resize_file(big, blob_format::kMaxBlobBytes);
  EXPECT_EQ(read_file_bytes(big).size(), blob_format::kMaxBlobBytes);
  std::filesystem::remove_all(dir);
}

TEST(Blob, AnInputScaleOfZeroIsRejectedThoughTheBlobIsWellFormed) {
  // GIVEN a valid blob whose input_scale[2] is then set to 0, with the checksum made valid again (a blob
  // that only a hand or a bug makes: write_blob refuses such parameters)
  NetworkParams p = small_params();
  Bytes b = write_blob(p);
  const BlobReport good = validate_blob(b);
  ASSERT_TRUE(good.ok());
  std::size_t at = 0;
  for (const auto& t : good.contents->tensors)
    if (t.name == "input_scale") at = t.offset + 2 * sizeof(float);
  ASSERT_GT(at, 0u);
  std::memset(b.data() + at, 0, sizeof(float));
  fix_checksum(b);
  // WHEN validated THEN it is rejected, naming the tensor, the input and the scale to use, with no network
  const BlobReport r = validate_blob(b);
  ASSERT_FALSE(r.ok());
  EXPECT_FALSE(r.params.has_value());
  EXPECT_NE(r.summary().find("tensor `input_scale` is 0 for input `" + p.spec().inputs[2].name + "`"),
            std::string::npos)
      << r.summary();
  // AND write_blob refuses the same parameters; a negative scale (a sensor mounted the other way) flies
  p.input_scale[2] = 0.0f;
  EXPECT_THROW(write_blob(p), ShapeError);
  p.input_scale[2] = -0.5f;
  EXPECT_TRUE(validate_blob(write_blob(p)).ok());
}

}  // namespace
}  // namespace snnpilot::snn
