// Writers of what torch.save produces (a zip of a pickle and raw storages),
// small enough to check by eye: for the .pth reader's tests and the fuzzers'
// seed corpus.
#ifndef ARIADNE_TESTS_MODEL_IO_TORCH_SAVE_WRITER_H_
#define ARIADNE_TESTS_MODEL_IO_TORCH_SAVE_WRITER_H_

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ariadne::model_io::torch_save {

inline void Put16(std::string* s, uint32_t v) {
  for (int i = 0; i < 2; ++i) s->push_back(static_cast<char>(v >> (8 * i)));
}
inline void Put32(std::string* s, uint64_t v) {
  for (int i = 0; i < 4; ++i) s->push_back(static_cast<char>(v >> (8 * i)));
}
inline void Put64(std::string* s, uint64_t v) {
  for (int i = 0; i < 8; ++i) s->push_back(static_cast<char>(v >> (8 * i)));
}

// CRC-32 as in ZIP, bit by bit: independent of the zlib the reader uses.
inline uint32_t Crc32(std::string_view data) {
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
inline std::string Zip(const std::vector<std::pair<std::string, std::string>>& entries,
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

inline std::string FloatBytes(const std::vector<float>& values) {
  std::string s(values.size() * 4, '\0');
  std::memcpy(s.data(), values.data(), s.size());
  return s;
}

inline uint32_t Bits(float f) {
  uint32_t b = 0;
  std::memcpy(&b, &f, sizeof(b));
  return b;
}

// Storage "0" holds a 3 x 2 matrix whose transpose is "fc.weight" (strides (1, 2)),
// with bit patterns that a float conversion would change (-0, a subnormal, a NaN).
inline const std::vector<float> kStorage0 = {1.5f,   -0.0f,
                                             1e-40f, std::bit_cast<float>(0x7fc12345u),
                                             -2.25f, std::numeric_limits<float>::infinity()};
// Storage "1": "fc.bias" starts at element 1.
inline const std::vector<float> kStorage1 = {10.0f, 11.0f, 12.0f, 13.0f};

inline TensorSpec WeightSpec() {
  return {.key = "0", .numel = 6, .size = {2, 3}, .stride = {1, 2}};
}
inline TensorSpec BiasSpec() {
  return {.key = "1", .numel = 4, .offset = 1, .size = {3}, .stride = {1}};
}

inline std::string TinyStateDictPickle(int protocol = 2) {
  return Pickle(protocol).StateDict({{"fc.weight", WeightSpec()}, {"fc.bias", BiasSpec()}}).Stop();
}

inline std::vector<std::pair<std::string, std::string>> TinyEntries(const std::string& pickle) {
  return {{"tiny/data.pkl", pickle},
          {"tiny/data/0", FloatBytes(kStorage0)},
          {"tiny/data/1", FloatBytes(kStorage1)},
          {"tiny/version", "3\n"}};
}

inline std::string TinyPth(ZipOptions options = {}) {
  return Zip(TinyEntries(TinyStateDictPickle()), options);
}

}  // namespace ariadne::model_io::torch_save

#endif  // ARIADNE_TESTS_MODEL_IO_TORCH_SAVE_WRITER_H_
