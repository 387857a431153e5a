#include "model_io/pth_reader.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/model_io/torch_save_writer.h"
#include "tests/test_paths.h"

namespace ariadne::model_io {
namespace {

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

using namespace torch_save;

// A training checkpoint as ARiADNE's driver saves it: state_dicts beside optimizer
// states, a scalar tensor and plain numbers.
std::string CheckpointPickle() {
  Pickle p;
  p.Op('}').Memo().Op('(');
  p.Str("episode").Int(123456789012);
  p.Str("policy_model").StateDict({{"fc.weight", WeightSpec()}, {"fc.bias", BiasSpec()}});
  TensorSpec q = BiasSpec();
  q.parameter = true;
  p.Str("q_net1_model").StateDict({{"q.bias", q}});
  p.Str("log_alpha").Tensor({.key = "1", .numel = 4, .size = {}, .stride = {}});
  p.Str("policy_optimizer").Op('}').Memo().Op('(');
  p.Str("state").Op('}').Memo();
  p.Str("param_groups").Op(']').Memo().Op('}').Memo().Op('(');
  p.Str("lr").Float(1e-5).Str("betas").Float(0.9).Float(0.999).Op(0x86).Memo();
  p.Str("amsgrad").Op(0x89).Str("foreach").Op('N').Str("params").Op(']').Memo();
  p.Op('(').Int(0).Int(1).Op('e');
  p.Op('u').Op('a');
  p.Op('u');
  p.Op('u');
  return p.Stop();
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / ("pth_reader_test_" + name)).string();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool ReadBytes(const std::string& bytes, std::vector<NamedTensor>* out, std::string* error,
               const std::string& key = "") {
  return ReadPthStateDictFromBytes(
      std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), out, error, key);
}

// Reads `bytes`, which may be anything: a failure must say why.
void ReadAnything(const std::string& bytes) {
  std::vector<NamedTensor> tensors;
  std::string error;
  if (!ReadBytes(bytes, &tensors, &error)) {
    EXPECT_FALSE(error.empty());
  }
}

void ExpectTinyStateDict(const std::vector<NamedTensor>& tensors) {
  ASSERT_EQ(tensors.size(), 2u);
  EXPECT_EQ(tensors[0].name, "fc.weight");
  EXPECT_EQ(tensors[0].shape, (std::vector<int64_t>{2, 3}));
  ASSERT_EQ(tensors[0].data.size(), 6u);
  // weight[i][j] = matrix[j][i] = storage[2 j + i].
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(Bits(tensors[0].data[3 * i + j]), Bits(kStorage0[2 * j + i])) << i << ", " << j;
    }
  }
  EXPECT_EQ(tensors[1].name, "fc.bias");
  EXPECT_EQ(tensors[1].shape, (std::vector<int64_t>{3}));
  EXPECT_EQ(tensors[1].data, (std::vector<float>{11.0f, 12.0f, 13.0f}));
}

// ---------------------------------------------------------------------------

TEST(PthReaderTest, ReadsTinyStateDictFromFile) {
  const std::string path = TempPath("tiny.pth");
  WriteFile(path, TinyPth());
  std::vector<NamedTensor> tensors;
  std::string error;
  ASSERT_TRUE(ReadPthStateDict(path, &tensors, &error)) << error;
  ExpectTinyStateDict(tensors);
}

TEST(PthReaderTest, ReadsDeflateZip64AndProtocol4) {
  std::vector<NamedTensor> tensors;
  std::string error;
  for (const ZipOptions options : {ZipOptions{.deflate = true}, ZipOptions{.zip64 = true},
                                   ZipOptions{.deflate = true, .zip64 = true}}) {
    SCOPED_TRACE(::testing::Message()
                 << "deflate " << options.deflate << " zip64 " << options.zip64);
    ASSERT_TRUE(ReadBytes(TinyPth(options), &tensors, &error)) << error;
    ExpectTinyStateDict(tensors);
  }
  ASSERT_TRUE(ReadBytes(Zip(TinyEntries(TinyStateDictPickle(4))), &tensors, &error)) << error;
  ExpectTinyStateDict(tensors);
}

TEST(PthReaderTest, ConvertsDoubleAndHalfStorages) {
  const std::vector<double> doubles = {0.1, -1e300, 3.0};
  std::string double_bytes(doubles.size() * 8, '\0');
  std::memcpy(double_bytes.data(), doubles.data(), double_bytes.size());
  // 1, -2, 2^-24 (the smallest subnormal), 65504 (the largest), -inf.
  std::string half_bytes;
  for (const uint32_t h : {0x3C00u, 0xC000u, 0x0001u, 0x7BFFu, 0xFC00u}) Put16(&half_bytes, h);
  const std::string pickle = Pickle()
                                 .StateDict({{"d",
                                              {.storage_type = "DoubleStorage",
                                               .key = "0",
                                               .numel = 3,
                                               .size = {3},
                                               .stride = {1}}},
                                             {"h",
                                              {.storage_type = "HalfStorage",
                                               .key = "1",
                                               .numel = 5,
                                               .size = {5},
                                               .stride = {1}}}})
                                 .Stop();
  std::vector<NamedTensor> tensors;
  std::string error;
  ASSERT_TRUE(
      ReadBytes(Zip({{"a/data.pkl", pickle}, {"a/data/0", double_bytes}, {"a/data/1", half_bytes}}),
                &tensors, &error))
      << error;
  ASSERT_EQ(tensors.size(), 2u);
  EXPECT_EQ(tensors[0].data,
            (std::vector<float>{0.1f, -std::numeric_limits<float>::infinity(), 3.0f}));
  EXPECT_EQ(tensors[1].data, (std::vector<float>{1.0f, -2.0f, 0x1p-24f, 65504.0f,
                                                 -std::numeric_limits<float>::infinity()}));
}

TEST(PthReaderTest, ChoosesStateDictOfCheckpoint) {
  const std::string pth = Zip(TinyEntries(CheckpointPickle()));
  std::vector<NamedTensor> tensors;
  std::string error;
  ASSERT_TRUE(ReadBytes(pth, &tensors, &error)) << error;
  ExpectTinyStateDict(tensors);

  ASSERT_TRUE(ReadBytes(pth, &tensors, &error, "q_net1_model")) << error;
  ASSERT_EQ(tensors.size(), 1u);
  EXPECT_EQ(tensors[0].name, "q.bias");
  EXPECT_EQ(tensors[0].data, (std::vector<float>{11.0f, 12.0f, 13.0f}));

  EXPECT_FALSE(ReadBytes(pth, &tensors, &error, "target_q_net1_model"));
  EXPECT_TRUE(Contains(error,
                       "no entry 'target_q_net1_model' in the checkpoint; its keys: "
                       "episode, policy_model, q_net1_model, log_alpha, policy_optimizer"));
  EXPECT_TRUE(tensors.empty());
  EXPECT_FALSE(ReadBytes(pth, &tensors, &error, "episode"));
  EXPECT_TRUE(Contains(error, "entry 'episode' is an int, not a state_dict"));
  // The optimizer state is a dict, but not of tensors.
  EXPECT_FALSE(ReadBytes(pth, &tensors, &error, "policy_optimizer"));
  EXPECT_TRUE(Contains(error, "entry 'state' of state_dict 'policy_optimizer' is a dict"));
}

TEST(PthReaderTest, TopLevelDictMustHoldOnlyTensors) {
  Pickle p;
  p.Op('}').Memo().Op('(').Str("critic").StateDict({{"fc.bias", BiasSpec()}});
  p.Str("episode").Int(7).Op('u');
  std::vector<NamedTensor> tensors;
  std::string error;
  EXPECT_FALSE(ReadBytes(Zip(TinyEntries(p.Stop())), &tensors, &error));
  EXPECT_TRUE(Contains(error,
                       "entry 'critic' of the state_dict is a dict, not a tensor (a "
                       "training checkpoint? pass the key of its state_dict; keys: "
                       "critic, episode)"));
  ASSERT_TRUE(ReadBytes(Zip(TinyEntries(p.Stop())), &tensors, &error, "critic")) << error;
  ASSERT_EQ(tensors.size(), 1u);
}

struct Malformed {
  const char* what;
  std::string bytes;
  const char* message_part;
};

std::vector<Malformed> MalformedInputs() {
  std::vector<Malformed> cases;
  cases.push_back({"empty", "", "empty file"});
  cases.push_back({"not a zip", "this is not a zip archive at all", "not a zip archive"});
  cases.push_back({"no data.pkl", Zip({{"tiny/version", "3\n"}}), "no <archive>/data.pkl"});
  const std::string pickle = TinyStateDictPickle();
  cases.push_back({"pickle cut inside an opcode", Zip(TinyEntries(pickle.substr(0, 40))),
                   "data.pkl offset 34 (opcode 0x58): truncated"});
  cases.push_back({"pickle cut after an opcode", Zip(TinyEntries(pickle.substr(0, 33))),
                   "data.pkl: truncated (no STOP opcode)"});
  cases.push_back({"unknown opcode", Zip(TinyEntries("\x80\x02\xff.")),
                   "data.pkl offset 2 (opcode 0xff): unsupported pickle opcode"});
  cases.push_back(
      {"protocol 6", Zip(TinyEntries("\x80\x06}.")), "pickle protocol 6 not supported"});
  cases.push_back(
      {"unknown callable",
       Zip(TinyEntries(Pickle().Global("os", "system").Str("ls").Op(0x85).Op('R').Stop())),
       "callable os.system not supported"});
  cases.push_back({"not a dict", Zip(TinyEntries(Pickle().Op(']').Stop())),
                   "data.pkl holds a list, not a dict"});
  cases.push_back({"stack underflow", Zip(TinyEntries("\x80\x02s.")), "stack underflow"});
  std::vector<std::pair<std::string, std::string>> entries = TinyEntries(pickle);
  entries.erase(entries.begin() + 2);
  cases.push_back({"storage missing", Zip(entries),
                   "tensor 'fc.bias': storage '1' (tiny/data/1) is not in the archive"});
  TensorSpec too_long = BiasSpec();
  too_long.size = {10};
  cases.push_back(
      {"tensor past its storage", Zip(TinyEntries(Pickle().StateDict({{"b", too_long}}).Stop())),
       "tensor 'b': size [10], stride [1] and offset 1 exceed storage '1' of 4 elements"});
  TensorSpec strided = WeightSpec();
  strided.stride = {1, 3};
  cases.push_back({"stride past its storage",
                   Zip(TinyEntries(Pickle().StateDict({{"w", strided}}).Stop())),
                   "tensor 'w': size [2, 3], stride [1, 3] and offset 0 exceed storage '0'"});
  TensorSpec wrong_numel = BiasSpec();
  wrong_numel.numel = 5;
  cases.push_back({"storage size",
                   Zip(TinyEntries(Pickle().StateDict({{"b", wrong_numel}}).Stop())),
                   "tensor 'b': storage '1' has 16 bytes, not 5 elements of 4"});
  // Sizes whose products wrap around in 64 bits: checked multiplications refuse them.
  TensorSpec huge_numel = BiasSpec();
  huge_numel.numel = (int64_t{1} << 62) + 4;  // * 4 bytes = 2^64 + 16: the entry's 16 if wrapped.
  cases.push_back({"storage bytes overflow",
                   Zip(TinyEntries(Pickle().StateDict({{"b", huge_numel}}).Stop())),
                   "tensor 'b': storage '1' has 16 bytes, not 4611686018427387908 elements of 4"});
  TensorSpec wrapping = WeightSpec();
  wrapping.size = {int64_t{1} << 32, int64_t{1} << 32};  // 2^64 elements, 0 when wrapped.
  wrapping.stride = {0, 0};
  cases.push_back({"element count overflow",
                   Zip(TinyEntries(Pickle().StateDict({{"w", wrapping}}).Stop())),
                   "tensor 'w': size [4294967296, 4294967296], stride [0, 0] and offset 0 exceed "
                   "storage '0'"});
  TensorSpec far_stride = WeightSpec();
  // The last element at 2^62 + 2 * 2^62, which wraps to -2^62: before the storage.
  far_stride.stride = {int64_t{1} << 62, int64_t{1} << 62};
  cases.push_back({"stride reach overflow",
                   Zip(TinyEntries(Pickle().StateDict({{"w", far_stride}}).Stop())),
                   "tensor 'w': size [2, 3], stride [4611686018427387904, 4611686018427387904] "
                   "and offset 0 exceed storage '0'"});
  TensorSpec long_storage = BiasSpec();
  long_storage.storage_type = "LongStorage";
  cases.push_back({"storage type",
                   Zip(TinyEntries(Pickle().StateDict({{"b", long_storage}}).Stop())),
                   "storage type torch.LongStorage not supported"});
  std::string corrupt = TinyPth();
  corrupt[corrupt.find(FloatBytes(kStorage0)) + 5] ^= 0x10;
  cases.push_back({"corrupt storage", corrupt, "entry 'tiny/data/0': CRC mismatch"});
  entries = TinyEntries(pickle);
  entries.push_back({"tiny/byteorder", "big"});
  cases.push_back({"big-endian", Zip(entries), "byteorder 'big' not supported"});
  cases.push_back(
      {"legacy format",
       std::string("\x80\x02\x8a\x0a\x6c\xfc\x9c\x46\xf9\x20\x6a\xa8\x50\x19", 14) + ".",
       "legacy torch.save format"});
  return cases;
}

TEST(PthReaderTest, RejectsMalformedInputsWithMessage) {
  for (const Malformed& m : MalformedInputs()) {
    SCOPED_TRACE(m.what);
    std::vector<NamedTensor> tensors(1);
    std::string error;
    EXPECT_FALSE(ReadBytes(m.bytes, &tensors, &error));
    EXPECT_TRUE(Contains(error, m.message_part));
    EXPECT_TRUE(tensors.empty());
  }
}

TEST(PthReaderTest, FileErrorsNameThePath) {
  std::vector<NamedTensor> tensors;
  std::string error;
  const std::string missing = TempPath("missing.pth");
  EXPECT_FALSE(ReadPthStateDict(missing, &tensors, &error));
  EXPECT_EQ(error, "cannot open " + missing + ": no such file");
  // A directory or a device where the file belongs is refused before any read.
  const std::string folder = TempPath("folder.pth");
  std::filesystem::create_directories(folder);
  EXPECT_FALSE(ReadPthStateDict(folder, &tensors, &error));
  EXPECT_EQ(error, "cannot read " + folder + ": not a regular file");
  EXPECT_FALSE(ReadPthStateDict("/dev/zero", &tensors, &error));
  EXPECT_EQ(error, "cannot read /dev/zero: not a regular file");
  const std::string empty = TempPath("empty.pth");
  WriteFile(empty, "");
  EXPECT_FALSE(ReadPthStateDict(empty, &tensors, &error));
  EXPECT_EQ(error, empty + ": empty file");
}

// Every truncation fails, and random byte changes never crash (run under
// -fsanitize=address,undefined to see reads outside the buffers): at the archive
// level, and inside data.pkl with the CRC made right again so the pickle runs.
TEST(PthReaderTest, SurvivesTruncationAndCorruptionOfTinyFile) {
  const std::string pth = TinyPth();
  std::vector<NamedTensor> tensors;
  std::string error;
  for (size_t n = 0; n < pth.size(); ++n) {
    EXPECT_FALSE(ReadBytes(pth.substr(0, n), &tensors, &error)) << n;
  }
  std::mt19937 rng(1234);
  const std::string pickle = TinyStateDictPickle();
  for (int i = 0; i < 3000; ++i) {
    std::string archive = pth;
    std::string mutated = pickle;
    for (int k = 1 + static_cast<int>(rng() % 3); k > 0; --k) {
      archive[rng() % archive.size()] = static_cast<char>(rng());
      mutated[rng() % mutated.size()] = static_cast<char>(rng());
    }
    ReadAnything(archive);
    ReadAnything(Zip(TinyEntries(mutated.substr(0, rng() % (mutated.size() + 1)))));
    ReadAnything(Zip(TinyEntries(mutated)));
  }
}

// ---------------------------------------------------------------------------
// The published-format fixture.

std::filesystem::path FixturePth() { return testing::ReferenceDir() / "policy_state_dict.pth"; }

std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

TEST(PthReaderTest, ReadsReferencePolicyBitExact) {
  const std::filesystem::path dir = testing::ReferenceDir();
  if (!std::filesystem::exists(FixturePth())) {
    GTEST_SKIP() << "reference fixtures not found at " << dir << " (set ARIADNE_SHARED_DIR)";
  }
  std::vector<NamedTensor> tensors;
  std::string error;
  ASSERT_TRUE(ReadPthStateDict(FixturePth().string(), &tensors, &error)) << error;

  const nlohmann::json manifest = nlohmann::json::parse(ReadWholeFile(dir / "policy_weights.json"));
  const std::string bin = ReadWholeFile(dir / "policy_weights.bin");
  ASSERT_EQ(bin.size(), manifest["total_floats"].get<size_t>() * 4);
  const nlohmann::json& entries = manifest["tensors"];
  ASSERT_EQ(tensors.size(), entries.size());
  for (size_t i = 0; i < tensors.size(); ++i) {
    const nlohmann::json& entry = entries[i];
    SCOPED_TRACE(entry["name"].get<std::string>());
    EXPECT_EQ(tensors[i].name, entry["name"].get<std::string>());
    EXPECT_EQ(tensors[i].shape, entry["shape"].get<std::vector<int64_t>>());
    const size_t offset = entry["offset_floats"].get<size_t>();
    ASSERT_LE((offset + tensors[i].data.size()) * 4, bin.size());
    EXPECT_EQ(
        std::memcmp(tensors[i].data.data(), bin.data() + offset * 4, tensors[i].data.size() * 4),
        0);
  }
}

// The archive offsets of a central directory entry (found by its name) and of its data.
struct EntryLocation {
  size_t directory = 0;
  size_t data = 0;
  size_t size = 0;
};

EntryLocation Locate(const std::string& zip, const std::string& name) {
  auto le = [&](size_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t{static_cast<uint8_t>(zip[at + i])} << (8 * i);
    return static_cast<size_t>(v);
  };
  for (size_t at = zip.find("PK\x01\x02"); at != std::string::npos;
       at = zip.find("PK\x01\x02", at + 4)) {
    if (zip.compare(at + 46, name.size(), name) == 0 && le(at + 28, 2) == name.size()) {
      const size_t header = le(at + 42, 4);
      return {at, header + 30 + le(header + 26, 2) + le(header + 28, 2), le(at + 24, 4)};
    }
  }
  return {};
}

TEST(PthReaderTest, SurvivesTruncationAndCorruptionOfReferenceFile) {
  if (!std::filesystem::exists(FixturePth())) GTEST_SKIP() << FixturePth() << " not found";
  const std::string pth = ReadWholeFile(FixturePth());
  const EntryLocation pickle = Locate(pth, "policy_state_dict/data.pkl");
  ASSERT_GT(pickle.size, 0u);
  std::vector<NamedTensor> tensors;
  std::string error;
  std::mt19937 rng(99);
  for (int i = 0; i < 40; ++i) {
    EXPECT_FALSE(ReadBytes(pth.substr(0, rng() % pth.size()), &tensors, &error));
  }
  // Changes in the central directory and end records.
  for (int i = 0; i < 100; ++i) {
    std::string archive = pth;
    archive[pickle.directory + rng() % (archive.size() - pickle.directory)] =
        static_cast<char>(rng());
    ReadAnything(archive);
  }
  // Changes inside data.pkl, with its CRC made right again.
  const std::string original(pth, pickle.data, pickle.size);
  for (int i = 0; i < 100; ++i) {
    std::string mutated = original;
    for (int k = 1 + static_cast<int>(rng() % 3); k > 0; --k) {
      mutated[rng() % mutated.size()] = static_cast<char>(rng());
    }
    std::string archive = pth;
    archive.replace(pickle.data, pickle.size, mutated);
    const uint32_t crc = Crc32(mutated);
    for (int b = 0; b < 4; ++b) {
      archive[pickle.directory + 16 + b] = static_cast<char>(crc >> (8 * b));
    }
    ReadAnything(archive);
  }
}

}  // namespace
}  // namespace ariadne::model_io
