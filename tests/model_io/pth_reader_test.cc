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

#include "tests/test_paths.h"

namespace ariadne::model_io {
namespace {

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// ---------------------------------------------------------------------------
// Writers of what torch.save produces, small enough to check by eye.

void Put16(std::string* s, uint32_t v) {
  for (int i = 0; i < 2; ++i) s->push_back(static_cast<char>(v >> (8 * i)));
}
void Put32(std::string* s, uint64_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>(v >> (8 * i)));
}
void Put64(std::string* s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s->push_back(static_cast<char>(v >> (8 * i)));
}

// CRC-32 as in ZIP, bit by bit: independent of the zlib the reader uses.
uint32_t Crc32(std::string_view data) {
  uint32_t crc = 0xFFFFFFFF;
  for (const char c : data) {
    crc ^= static_cast<uint8_t>(c);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

struct ZipOptions {
  // Deflate (method 8) in stored deflate blocks, which any inflater reads.
  bool deflate = false;
  // Central directory sizes and offsets saturated and given in zip64 extra fields,
  // with zip64 end records, as PyTorch writes large archives.
  bool zip64 = false;
};

// A ZIP archive laid out as torch.save lays it out: local headers whose extra field
// "FB" pads the data to 64 bytes, then the central directory and end records.
std::string Zip(const std::vector<std::pair<std::string, std::string>>& entries,
                ZipOptions options = {}) {
  std::string zip, directory;
  const uint16_t method = options.deflate ? 8 : 0;
  for (const auto& [name, data] : entries) {
    std::string stored = data;
    if (options.deflate) {
      stored.clear();
      size_t pos = 0;
      do {
        const size_t n = std::min<size_t>(data.size() - pos, 0xFFFF);
        stored.push_back(pos + n == data.size() ? 1 : 0);  // BFINAL, BTYPE 00 (stored).
        Put16(&stored, n);
        Put16(&stored, ~n & 0xFFFF);
        stored.append(data, pos, n);
        pos += n;
      } while (pos < data.size());
    }
    const uint64_t offset = zip.size();
    const size_t unpadded = offset + 30 + name.size() + 4;
    const size_t padding = (64 - unpadded % 64) % 64;
    Put32(&zip, 0x04034b50);
    Put16(&zip, 20);  // Version needed.
    Put16(&zip, 0);   // Flags.
    Put16(&zip, method);
    Put32(&zip, 0);  // Time and date.
    Put32(&zip, Crc32(data));
    Put32(&zip, stored.size());
    Put32(&zip, data.size());
    Put16(&zip, name.size());
    Put16(&zip, 4 + padding);
    zip += name;
    zip += "FB";
    Put16(&zip, padding);
    zip.append(padding, 'Z');
    zip += stored;

    const uint64_t saturated = 0xFFFFFFFF;
    Put32(&directory, 0x02014b50);
    Put16(&directory, 45);  // Version made by.
    Put16(&directory, 45);  // Version needed.
    Put16(&directory, 0);
    Put16(&directory, method);
    Put32(&directory, 0);
    Put32(&directory, Crc32(data));
    Put32(&directory, options.zip64 ? saturated : stored.size());
    Put32(&directory, options.zip64 ? saturated : data.size());
    Put16(&directory, name.size());
    Put16(&directory, options.zip64 ? 4 + 24 : 0);
    Put16(&directory, 0);  // Comment length.
    Put16(&directory, 0);  // Disk.
    Put16(&directory, 0);  // Internal attributes.
    Put32(&directory, 0);  // External attributes.
    Put32(&directory, options.zip64 ? saturated : offset);
    directory += name;
    if (options.zip64) {
      Put16(&directory, 1);
      Put16(&directory, 24);
      Put64(&directory, data.size());
      Put64(&directory, stored.size());
      Put64(&directory, offset);
    }
  }
  const uint64_t directory_offset = zip.size();
  zip += directory;
  if (options.zip64) {
    const uint64_t record = zip.size();
    Put32(&zip, 0x06064b50);
    Put64(&zip, 44);  // Size of the rest of the record.
    Put16(&zip, 45);
    Put16(&zip, 45);
    Put32(&zip, 0);
    Put32(&zip, 0);
    Put64(&zip, entries.size());
    Put64(&zip, entries.size());
    Put64(&zip, directory.size());
    Put64(&zip, directory_offset);
    Put32(&zip, 0x07064b50);
    Put32(&zip, 0);
    Put64(&zip, record);
    Put32(&zip, 1);
  }
  Put32(&zip, 0x06054b50);
  Put32(&zip, 0);  // Disk numbers.
  Put16(&zip, options.zip64 ? 0xFFFF : entries.size());
  Put16(&zip, options.zip64 ? 0xFFFF : entries.size());
  Put32(&zip, options.zip64 ? 0xFFFFFFFF : directory.size());
  Put32(&zip, options.zip64 ? 0xFFFFFFFF : directory_offset);
  Put16(&zip, 0);  // Comment length.
  return zip;
}

struct TensorSpec {
  std::string storage_type = "FloatStorage";
  std::string key;
  int64_t numel = 0;
  int64_t offset = 0;
  std::vector<int64_t> size;
  std::vector<int64_t> stride;
  bool parameter = false;  // Wrapped in torch._utils._rebuild_parameter.
};

// A pickle as Python's pickler writes it for torch.save: protocol 2 (BINUNICODE,
// GLOBAL, BINPUT), or protocol 4 (FRAME, SHORT_BINUNICODE, STACK_GLOBAL, MEMOIZE).
class Pickle {
 public:
  explicit Pickle(int protocol = 2) : protocol_(protocol) {
    Op(0x80).Byte(protocol);
    if (protocol >= 4) Op(0x95).Bytes(std::string(8, '\0'));
  }

  Pickle& Op(uint8_t op) { return Byte(op); }
  Pickle& Byte(int b) {
    bytes_.push_back(static_cast<char>(b));
    return *this;
  }
  Pickle& Bytes(const std::string& s) {
    bytes_ += s;
    return *this;
  }
  Pickle& Str(const std::string& s) {
    if (protocol_ >= 4 && s.size() < 256) {
      Op(0x8c).Byte(static_cast<int>(s.size()));
    } else {
      Op('X');
      Put32(&bytes_, s.size());
    }
    return Bytes(s).Memo();
  }
  Pickle& Int(int64_t v) {
    if (v >= 0 && v < 256) return Op('K').Byte(static_cast<int>(v));
    if (v >= 0 && v < 65536) {
      Op('M');
      Put16(&bytes_, v);
      return *this;
    }
    if (v >= std::numeric_limits<int32_t>::min() && v <= std::numeric_limits<int32_t>::max()) {
      Op('J');
      Put32(&bytes_, static_cast<uint64_t>(v));
      return *this;
    }
    Op(0x8a).Byte(8);
    Put64(&bytes_, static_cast<uint64_t>(v));
    return *this;
  }
  Pickle& Float(double v) {
    uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    Op('G');
    for (int i = 7; i >= 0; --i) Byte(static_cast<int>(bits >> (8 * i) & 0xFF));
    return *this;
  }
  Pickle& Global(const std::string& module, const std::string& name) {
    if (protocol_ >= 4) return Str(module).Str(name).Op(0x93).Memo();
    return Op('c').Bytes(module + "\n" + name + "\n").Memo();
  }
  // Stores the top of the stack in the next memo slot.
  Pickle& Memo() {
    if (protocol_ >= 4) {
      Op(0x94);
    } else if (memo_ < 256) {
      Op('q').Byte(memo_);
    } else {
      Op('r');
      Put32(&bytes_, memo_);
    }
    ++memo_;
    return *this;
  }
  Pickle& Get(int index) {
    if (index < 256) return Op('h').Byte(index);
    Op('j');
    Put32(&bytes_, index);
    return *this;
  }
  Pickle& IntTuple(const std::vector<int64_t>& values) {
    if (values.empty()) return Op(')');
    if (values.size() > 3) Op('(');
    for (const int64_t v : values) Int(v);
    return Op(values.size() > 3 ? 't' : 0x85 + static_cast<int>(values.size()) - 1).Memo();
  }
  Pickle& OrderedDict() { return Global("collections", "OrderedDict").Op(')').Op('R').Memo(); }
  Pickle& Tensor(const TensorSpec& t) {
    if (t.parameter) Global("torch._utils", "_rebuild_parameter").Op('(');
    Global("torch._utils", "_rebuild_tensor_v2").Op('(');
    Op('(').Str("storage").Global("torch", t.storage_type).Str(t.key).Str("cpu").Int(t.numel);
    Op('t').Memo().Op('Q');
    Int(t.offset).IntTuple(t.size).IntTuple(t.stride).Op(0x89).OrderedDict();
    Op('t').Memo().Op('R').Memo();
    if (t.parameter) Op(0x88).OrderedDict().Op('t').Op('R').Memo();
    return *this;
  }
  // An OrderedDict of tensors with the state_dict's _metadata set by BUILD.
  Pickle& StateDict(const std::vector<std::pair<std::string, TensorSpec>>& tensors) {
    OrderedDict().Op('(');
    for (const auto& [name, spec] : tensors) Str(name).Tensor(spec);
    Op('u').Op('}').Memo().Str("_metadata").OrderedDict();
    Op('(').Str("").Op('}').Memo().Str("version").Int(1).Op('s').Op('u');
    return Op('s').Op('b');
  }
  std::string Stop() { return bytes_ + "."; }

 private:
  int protocol_;
  int memo_ = 0;
  std::string bytes_;
};

std::string FloatBytes(const std::vector<float>& values) {
  std::string s(values.size() * 4, '\0');
  std::memcpy(s.data(), values.data(), s.size());
  return s;
}

uint32_t Bits(float f) {
  uint32_t b = 0;
  std::memcpy(&b, &f, sizeof(b));
  return b;
}

// Storage "0" holds a 3 x 2 matrix whose transpose is "fc.weight" (strides (1, 2)),
// with bit patterns that a float conversion would change (-0, a subnormal, a NaN).
const std::vector<float> kStorage0 = {1.5f,   -0.0f,
                                      1e-40f, std::bit_cast<float>(0x7fc12345u),
                                      -2.25f, std::numeric_limits<float>::infinity()};
// Storage "1": "fc.bias" starts at element 1.
const std::vector<float> kStorage1 = {10.0f, 11.0f, 12.0f, 13.0f};

TensorSpec WeightSpec() { return {.key = "0", .numel = 6, .size = {2, 3}, .stride = {1, 2}}; }
TensorSpec BiasSpec() { return {.key = "1", .numel = 4, .offset = 1, .size = {3}, .stride = {1}}; }

std::string TinyStateDictPickle(int protocol = 2) {
  return Pickle(protocol).StateDict({{"fc.weight", WeightSpec()}, {"fc.bias", BiasSpec()}}).Stop();
}

std::vector<std::pair<std::string, std::string>> TinyEntries(const std::string& pickle) {
  return {{"tiny/data.pkl", pickle},
          {"tiny/data/0", FloatBytes(kStorage0)},
          {"tiny/data/1", FloatBytes(kStorage1)},
          {"tiny/version", "3\n"}};
}

std::string TinyPth(ZipOptions options = {}) {
  return Zip(TinyEntries(TinyStateDictPickle()), options);
}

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
