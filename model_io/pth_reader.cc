#include "model_io/pth_reader.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "ariadne/checked_size.h"
#include "model_io/model_writer.h"

namespace ariadne::model_io {
namespace {

bool Fail(std::string* error, std::string message) {
  *error = std::move(message);
  return false;
}

uint16_t Le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | p[1] << 8); }
uint32_t Le32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}
uint64_t Le64(const uint8_t* p) { return uint64_t{Le32(p)} | uint64_t{Le32(p + 4)} << 32; }

// True when [offset, offset + length) lies within `size` bytes.
bool InBounds(uint64_t offset, uint64_t length, uint64_t size) {
  return offset <= size && length <= size - offset;
}

// ---------------------------------------------------------------------------
// ZIP, after PKWARE's APPNOTE.TXT 6.3: the end of central directory record
// (with its zip64 locator and record), the central directory, local headers.

constexpr uint32_t kLocalHeaderSignature = 0x04034b50;
constexpr uint32_t kCentralHeaderSignature = 0x02014b50;
constexpr uint32_t kEndSignature = 0x06054b50;
constexpr uint32_t kZip64EndSignature = 0x06064b50;
constexpr uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr uint64_t kLocalHeaderSize = 30;
constexpr uint64_t kCentralHeaderSize = 46;
constexpr uint64_t kEndSize = 22;
constexpr uint64_t kZip64EndSize = 56;
constexpr uint64_t kZip64LocatorSize = 20;
constexpr uint64_t kMaxCommentSize = 0xFFFF;
constexpr uint16_t kZip64ExtraId = 0x0001;
constexpr uint64_t kSaturated32 = 0xFFFFFFFF;
constexpr uint16_t kMethodStored = 0;
constexpr uint16_t kMethodDeflate = 8;
constexpr uint16_t kFlagEncrypted = 1;

struct ZipEntry {
  std::string name;
  uint16_t flags = 0;
  uint16_t method = 0;
  uint32_t crc = 0;
  uint64_t compressed_size = 0;
  uint64_t size = 0;
  uint64_t local_header_offset = 0;
};

// Replaces the saturated 32-bit sizes and offset of `entry` by the 64-bit values of
// its zip64 extra field, which holds, in this order, those of them that are saturated.
bool ApplyZip64Extra(const uint8_t* extra, uint64_t length, ZipEntry* entry, std::string* error) {
  uint64_t* const fields[] = {&entry->size, &entry->compressed_size, &entry->local_header_offset};
  uint64_t pos = 0;
  while (length - pos >= 4) {
    const uint16_t id = Le16(extra + pos);
    const uint64_t field_length = Le16(extra + pos + 2);
    pos += 4;
    if (field_length > length - pos) {
      return Fail(error, "entry '" + entry->name + "': malformed extra field");
    }
    if (id == kZip64ExtraId) {
      uint64_t at = 0;
      for (uint64_t* field : fields) {
        if (*field != kSaturated32) continue;
        if (field_length - at < 8) {
          return Fail(error, "entry '" + entry->name + "': zip64 extra field too short");
        }
        *field = Le64(extra + pos + at);
        at += 8;
      }
      return true;
    }
    pos += field_length;
  }
  for (const uint64_t* field : fields) {
    if (*field == kSaturated32) {
      return Fail(error, "entry '" + entry->name + "': saturated size without a zip64 extra field");
    }
  }
  return true;
}

// Raw deflate data (RFC 1951) inflated into `*out`, which must come to exactly
// `size` bytes. Grows `*out` with the data, so a wrong `size` costs no memory.
bool Inflate(std::span<const uint8_t> compressed, uint64_t size, std::vector<uint8_t>* out,
             std::string* error) {
  z_stream stream{};
  if (inflateInit2(&stream, -MAX_WBITS) != Z_OK) return Fail(error, "zlib: inflateInit2 failed");
  out->clear();
  std::array<uint8_t, 1 << 16> chunk;
  uint64_t fed = 0;
  std::string message;
  while (true) {
    if (stream.avail_in == 0) {
      const uint64_t take =
          std::min<uint64_t>(compressed.size() - fed, std::numeric_limits<uInt>::max());
      // zlib only reads through next_in.
      stream.next_in = const_cast<Bytef*>(compressed.data() + fed);
      stream.avail_in = static_cast<uInt>(take);
      fed += take;
    }
    stream.next_out = chunk.data();
    stream.avail_out = static_cast<uInt>(chunk.size());
    const int status = inflate(&stream, Z_NO_FLUSH);
    const uint64_t produced = chunk.size() - stream.avail_out;
    if (produced > size - out->size()) {
      message = "inflates to more than the declared " + std::to_string(size) + " bytes";
      break;
    }
    out->insert(out->end(), chunk.data(), chunk.data() + produced);
    if (status == Z_STREAM_END) break;
    if (status == Z_BUF_ERROR && stream.avail_in == 0 && fed == compressed.size()) {
      message = "deflate data truncated";
      break;
    }
    if (status != Z_OK) {
      message = "corrupt deflate data";
      break;
    }
  }
  inflateEnd(&stream);
  if (!message.empty()) return Fail(error, message);
  if (out->size() != size) {
    return Fail(error, "inflates to " + std::to_string(out->size()) + " bytes, not the declared " +
                           std::to_string(size));
  }
  return true;
}

class ZipArchive {
 public:
  // Reads the central directory of `bytes`, which must outlive the archive.
  bool Open(std::span<const uint8_t> bytes, std::string* error);

  const std::vector<ZipEntry>& entries() const { return entries_; }
  // nullptr when the archive has no entry of that name.
  const ZipEntry* Find(const std::string& name) const {
    const auto it = index_.find(name);
    return it == index_.end() ? nullptr : &entries_[it->second];
  }
  // The contents of `entry`: a view of the archive's bytes for a stored entry, of
  // `*inflated` for a deflated one. Checks the CRC unless the archive left it 0
  // (torch.save can skip CRCs since PyTorch 2.6; torch.load never checks them).
  bool Read(const ZipEntry& entry, std::vector<uint8_t>* inflated,
            std::span<const uint8_t>* contents, std::string* error) const;

 private:
  std::span<const uint8_t> bytes_;
  std::vector<ZipEntry> entries_;
  std::unordered_map<std::string, size_t> index_;
};

bool ZipArchive::Open(std::span<const uint8_t> bytes, std::string* error) {
  bytes_ = bytes;
  const uint8_t* b = bytes.data();
  const uint64_t n = bytes.size();
  if (n < kEndSize) return Fail(error, "not a zip archive (" + std::to_string(n) + " bytes)");
  // The end record is last but for a comment of up to 65535 bytes.
  const uint64_t lowest = n - kEndSize > kMaxCommentSize ? n - kEndSize - kMaxCommentSize : 0;
  uint64_t end = n;
  for (uint64_t pos = n - kEndSize + 1; pos-- > lowest;) {
    if (Le32(b + pos) == kEndSignature && Le16(b + pos + 20) <= n - kEndSize - pos) {
      end = pos;
      break;
    }
  }
  if (end == n) return Fail(error, "not a zip archive (no end of central directory record)");
  uint64_t count = Le16(b + end + 10);
  uint64_t dir_size = Le32(b + end + 12);
  uint64_t dir_offset = Le32(b + end + 16);
  if (end >= kZip64LocatorSize && Le32(b + end - kZip64LocatorSize) == kZip64LocatorSignature) {
    const uint64_t record = Le64(b + end - kZip64LocatorSize + 8);
    if (!InBounds(record, kZip64EndSize, n) || Le32(b + record) != kZip64EndSignature) {
      return Fail(error, "zip64 end of central directory record missing");
    }
    count = Le64(b + record + 32);
    dir_size = Le64(b + record + 40);
    dir_offset = Le64(b + record + 48);
  }
  if (!InBounds(dir_offset, dir_size, n)) return Fail(error, "central directory outside the file");
  const uint64_t dir_end = dir_offset + dir_size;
  uint64_t pos = dir_offset;
  for (uint64_t i = 0; i < count; ++i) {
    const uint8_t* h = b + pos;
    if (dir_end - pos < kCentralHeaderSize || Le32(h) != kCentralHeaderSignature) {
      return Fail(error, "central directory entry " + std::to_string(i) + " is malformed");
    }
    const uint64_t name_length = Le16(h + 28);
    const uint64_t extra_length = Le16(h + 30);
    const uint64_t comment_length = Le16(h + 32);
    const uint64_t record_size = kCentralHeaderSize + name_length + extra_length + comment_length;
    if (dir_end - pos < record_size) {
      return Fail(error, "central directory entry " + std::to_string(i) + " is truncated");
    }
    ZipEntry entry;
    entry.name.assign(reinterpret_cast<const char*>(h + kCentralHeaderSize), name_length);
    entry.flags = Le16(h + 8);
    entry.method = Le16(h + 10);
    entry.crc = Le32(h + 16);
    entry.compressed_size = Le32(h + 20);
    entry.size = Le32(h + 24);
    entry.local_header_offset = Le32(h + 42);
    if (!ApplyZip64Extra(h + kCentralHeaderSize + name_length, extra_length, &entry, error)) {
      return false;
    }
    if (!index_.emplace(entry.name, entries_.size()).second) {
      return Fail(error, "duplicate entry '" + entry.name + "'");
    }
    entries_.push_back(std::move(entry));
    pos += record_size;
  }
  return true;
}

bool ZipArchive::Read(const ZipEntry& entry, std::vector<uint8_t>* inflated,
                      std::span<const uint8_t>* contents, std::string* error) const {
  const std::string where = "entry '" + entry.name + "': ";
  const uint8_t* b = bytes_.data();
  const uint64_t header = entry.local_header_offset;
  if (!InBounds(header, kLocalHeaderSize, bytes_.size()) ||
      Le32(b + header) != kLocalHeaderSignature) {
    return Fail(error, where + "no local header at offset " + std::to_string(header));
  }
  // The local header's own name and extra field (PyTorch pads there to align the data).
  const uint64_t data = header + kLocalHeaderSize + Le16(b + header + 26) + Le16(b + header + 28);
  if (!InBounds(data, entry.compressed_size, bytes_.size())) {
    return Fail(error, where + "data outside the file");
  }
  if ((entry.flags & kFlagEncrypted) != 0) return Fail(error, where + "encrypted");
  const std::span<const uint8_t> raw = bytes_.subspan(data, entry.compressed_size);
  if (entry.method == kMethodStored) {
    if (entry.compressed_size != entry.size) {
      return Fail(error, where + "stored with differing sizes");
    }
    *contents = raw;
  } else if (entry.method == kMethodDeflate) {
    if (!Inflate(raw, entry.size, inflated, error)) return Fail(error, where + *error);
    *contents = *inflated;
  } else {
    return Fail(error, where + "compression method " + std::to_string(entry.method) +
                           " not supported (only stored and deflate)");
  }
  if (entry.crc != 0 && crc32_z(0, contents->data(), contents->size()) != entry.crc) {
    return Fail(error, where + "CRC mismatch (corrupt file)");
  }
  return true;
}

// ---------------------------------------------------------------------------
// Pickle, after Python's Lib/pickletools.py, which documents every opcode.

enum class Kind : uint8_t {
  kNone,
  kBool,
  kInt,
  kFloat,
  kString,
  kGlobal,
  kTuple,
  kList,
  kDict,
  kStorage,
  kTensor
};

// The kind with its article, for messages: "an int", "a dict", "None".
const char* KindName(Kind kind) {
  switch (kind) {
    case Kind::kNone:
      return "None";
    case Kind::kBool:
      return "a bool";
    case Kind::kInt:
      return "an int";
    case Kind::kFloat:
      return "a float";
    case Kind::kString:
      return "a str";
    case Kind::kGlobal:
      return "a global";
    case Kind::kTuple:
      return "a tuple";
    case Kind::kList:
      return "a list";
    case Kind::kDict:
      return "a dict";
    case Kind::kStorage:
      return "a storage";
    case Kind::kTensor:
      return "a tensor";
  }
  return "?";
}

// A value on the pickle machine's stack. Numbers are held inline; every other kind
// is an index into the Unpickler's pool of that kind, so that copies (from the memo)
// share one object, as in Python.
struct Value {
  Kind kind = Kind::kNone;
  int64_t number = 0;  // kBool, kInt: the value; other kinds but kFloat: the pool index.
  double real = 0.0;   // kFloat.
};

struct Storage {
  std::string type;  // Its class, e.g. "torch.FloatStorage".
  std::string key;   // The archive's entry data/<key>.
  int64_t numel = 0;
};

struct Tensor {
  size_t storage = 0;
  int64_t offset = 0;  // In elements.
  std::vector<int64_t> size;
  std::vector<int64_t> stride;  // In elements, one per dimension.
};

enum Opcode : uint8_t {
  kOpMark = '(',
  kOpEmptyTuple = ')',
  kOpStop = '.',
  kOpBinFloat = 'G',
  kOpBinInt = 'J',
  kOpBinInt1 = 'K',
  kOpBinInt2 = 'M',
  kOpNone = 'N',
  kOpBinPersId = 'Q',
  kOpReduce = 'R',
  kOpBinUnicode = 'X',
  kOpEmptyList = ']',
  kOpAppend = 'a',
  kOpBuild = 'b',
  kOpGlobal = 'c',
  kOpAppends = 'e',
  kOpBinGet = 'h',
  kOpLongBinGet = 'j',
  kOpBinPut = 'q',
  kOpLongBinPut = 'r',
  kOpSetItem = 's',
  kOpTuple = 't',
  kOpSetItems = 'u',
  kOpEmptyDict = '}',
  kOpProto = 0x80,
  kOpTuple1 = 0x85,
  kOpTuple2 = 0x86,
  kOpTuple3 = 0x87,
  kOpNewTrue = 0x88,
  kOpNewFalse = 0x89,
  kOpLong1 = 0x8a,
  kOpShortBinUnicode = 0x8c,
  kOpStackGlobal = 0x93,
  kOpMemoize = 0x94,
  kOpFrame = 0x95,
};

constexpr int kHighestProtocol = 5;

// Runs a pickle on a stack machine that builds values only (no code runs): each
// opcode reads its argument bounds-checked, pops what it needs from above the last
// MARK, and pushes its result.
class Unpickler {
 public:
  explicit Unpickler(std::span<const uint8_t> pickle) : pickle_(pickle) {}

  // Runs up to STOP and returns the object built in `*result`; false with the
  // offset and opcode of the failure in `*error`.
  bool Run(Value* result, std::string* error);

  const std::string& str(const Value& v) const { return strings_[v.number]; }
  const std::vector<std::pair<Value, Value>>& dict(const Value& v) const {
    return dicts_[v.number];
  }
  const Storage& storage(const Tensor& t) const { return storages_[t.storage]; }
  const Tensor& tensor(const Value& v) const { return tensors_[v.number]; }

 private:
  // Executes the opcode `op`; sets `*stop` at STOP.
  bool Step(uint8_t op, Value* result, bool* stop);
  bool Reduce(const Value& callable, const Value& args, Value* result);
  bool RebuildTensor(const std::vector<Value>& args, Value* result);
  bool PersistentLoad(const Value& pid, Value* result);

  // The next `n` bytes of the pickle.
  bool Take(uint64_t n, const uint8_t** bytes);
  uint64_t TakeLe(uint64_t n, bool* ok);
  // The bytes up to the next newline, which is consumed.
  bool TakeLine(std::string* line);
  // Values on the stack above the last MARK.
  size_t Available() const { return stack_.size() - (marks_.empty() ? 0 : marks_.back()); }
  bool Pop(Value* v);
  bool PopN(size_t n, std::vector<Value>* items);
  // The values above the last MARK, which is removed.
  bool PopMark(std::vector<Value>* items);
  // The value on top of the stack, below any MARK; nullptr when there is none.
  Value* Top() { return Available() == 0 ? nullptr : &stack_.back(); }
  Value Add(std::string s, Kind kind);
  Value Add(std::vector<Value> items, Kind kind);
  bool IntTuple(const Value& v, std::vector<int64_t>* out) const;
  bool Error(std::string message) {
    message_ = std::move(message);
    return false;
  }

  std::span<const uint8_t> pickle_;
  uint64_t pos_ = 0;
  std::vector<Value> stack_;
  std::vector<size_t> marks_;  // Stack sizes at each open MARK.
  std::unordered_map<uint32_t, Value> memo_;
  std::vector<std::string> strings_;           // kString and kGlobal ("module.name").
  std::vector<std::vector<Value>> sequences_;  // kTuple and kList.
  std::vector<std::vector<std::pair<Value, Value>>> dicts_;
  std::vector<Storage> storages_;
  std::vector<Tensor> tensors_;
  std::string message_;
};

bool Unpickler::Run(Value* result, std::string* error) {
  while (true) {
    const uint64_t op_pos = pos_;
    const uint8_t* op = nullptr;
    if (!Take(1, &op)) return Fail(error, "data.pkl: truncated (no STOP opcode)");
    bool stop = false;
    if (!Step(*op, result, &stop)) {
      char opcode[8];
      std::snprintf(opcode, sizeof(opcode), "0x%02x", *op);
      return Fail(error, "data.pkl offset " + std::to_string(op_pos) + " (opcode " + opcode +
                             "): " + message_);
    }
    if (stop) return true;
  }
}

bool Unpickler::Step(uint8_t op, Value* result, bool* stop) {
  bool ok = true;
  switch (op) {
    case kOpProto: {
      const uint64_t protocol = TakeLe(1, &ok);
      if (!ok) return false;
      if (protocol > kHighestProtocol) {
        return Error("pickle protocol " + std::to_string(protocol) + " not supported");
      }
      return true;
    }
    case kOpFrame:  // A read-ahead hint (protocol 4).
      TakeLe(8, &ok);
      return ok;
    case kOpStop:
      if (!Pop(result)) return false;
      *stop = true;
      return true;
    case kOpMark:
      marks_.push_back(stack_.size());
      return true;
    case kOpNone:
      stack_.push_back(Value{});
      return true;
    case kOpNewTrue:
    case kOpNewFalse:
      stack_.push_back(Value{.kind = Kind::kBool, .number = op == kOpNewTrue ? 1 : 0});
      return true;
    case kOpBinInt1:
    case kOpBinInt2:
    case kOpBinInt: {
      const uint64_t n = op == kOpBinInt1 ? 1 : op == kOpBinInt2 ? 2 : 4;
      const uint64_t v = TakeLe(n, &ok);
      if (!ok) return false;
      const int64_t number = op == kOpBinInt ? static_cast<int32_t>(v) : static_cast<int64_t>(v);
      stack_.push_back(Value{.kind = Kind::kInt, .number = number});
      return true;
    }
    case kOpLong1: {
      // n bytes of two's complement, little-endian.
      const uint64_t n = TakeLe(1, &ok);
      if (!ok) return false;
      if (n > 8) return Error("LONG1 of " + std::to_string(n) + " bytes exceeds 64 bits");
      uint64_t v = TakeLe(n, &ok);
      if (!ok) return false;
      if (n > 0 && n < 8 && (v >> (8 * n - 1)) != 0) v |= ~uint64_t{0} << (8 * n);
      stack_.push_back(Value{.kind = Kind::kInt, .number = static_cast<int64_t>(v)});
      return true;
    }
    case kOpBinFloat: {
      const uint8_t* p = nullptr;
      if (!Take(8, &p)) return false;
      uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = bits << 8 | p[i];  // Big-endian.
      stack_.push_back(Value{.kind = Kind::kFloat, .real = std::bit_cast<double>(bits)});
      return true;
    }
    case kOpBinUnicode:
    case kOpShortBinUnicode: {
      const uint64_t length = TakeLe(op == kOpBinUnicode ? 4 : 1, &ok);
      const uint8_t* p = nullptr;
      if (!ok || !Take(length, &p)) return false;
      stack_.push_back(Add(std::string(reinterpret_cast<const char*>(p), length), Kind::kString));
      return true;
    }
    case kOpEmptyDict:
      dicts_.emplace_back();
      stack_.push_back(
          Value{.kind = Kind::kDict, .number = static_cast<int64_t>(dicts_.size() - 1)});
      return true;
    case kOpEmptyList:
      stack_.push_back(Add(std::vector<Value>(), Kind::kList));
      return true;
    case kOpEmptyTuple:
      stack_.push_back(Add(std::vector<Value>(), Kind::kTuple));
      return true;
    case kOpTuple:
    case kOpTuple1:
    case kOpTuple2:
    case kOpTuple3: {
      std::vector<Value> items;
      if (op == kOpTuple ? !PopMark(&items) : !PopN(op - kOpTuple1 + 1, &items)) return false;
      stack_.push_back(Add(std::move(items), Kind::kTuple));
      return true;
    }
    case kOpBinPut:
    case kOpLongBinPut: {
      const uint64_t index = TakeLe(op == kOpBinPut ? 1 : 4, &ok);
      if (!ok) return false;
      const Value* top = Top();
      if (top == nullptr) return Error("memo put with an empty stack");
      memo_[static_cast<uint32_t>(index)] = *top;
      return true;
    }
    case kOpMemoize: {
      const Value* top = Top();
      if (top == nullptr) return Error("MEMOIZE with an empty stack");
      const uint32_t index = static_cast<uint32_t>(memo_.size());
      memo_[index] = *top;
      return true;
    }
    case kOpBinGet:
    case kOpLongBinGet: {
      const uint64_t index = TakeLe(op == kOpBinGet ? 1 : 4, &ok);
      if (!ok) return false;
      const auto it = memo_.find(static_cast<uint32_t>(index));
      if (it == memo_.end()) return Error("memo entry " + std::to_string(index) + " missing");
      stack_.push_back(it->second);
      return true;
    }
    case kOpGlobal: {
      std::string module, name;
      if (!TakeLine(&module) || !TakeLine(&name)) return false;
      stack_.push_back(Add(module + "." + name, Kind::kGlobal));
      return true;
    }
    case kOpStackGlobal: {
      std::vector<Value> parts;
      if (!PopN(2, &parts)) return false;
      if (parts[0].kind != Kind::kString || parts[1].kind != Kind::kString) {
        return Error("STACK_GLOBAL needs two strings");
      }
      stack_.push_back(Add(str(parts[0]) + "." + str(parts[1]), Kind::kGlobal));
      return true;
    }
    case kOpSetItem:
    case kOpSetItems: {
      std::vector<Value> items;
      if (op == kOpSetItem ? !PopN(2, &items) : !PopMark(&items)) return false;
      if (items.size() % 2 != 0) return Error("SETITEMS with an odd number of values");
      const Value* target = Top();
      if (target == nullptr || target->kind != Kind::kDict)
        return Error("setting items of no dict");
      auto& dict = dicts_[target->number];
      for (size_t i = 0; i < items.size(); i += 2) dict.emplace_back(items[i], items[i + 1]);
      return true;
    }
    case kOpAppend:
    case kOpAppends: {
      std::vector<Value> items;
      if (op == kOpAppend ? !PopN(1, &items) : !PopMark(&items)) return false;
      const Value* target = Top();
      if (target == nullptr || target->kind != Kind::kList) return Error("appending to no list");
      auto& list = sequences_[target->number];
      list.insert(list.end(), items.begin(), items.end());
      return true;
    }
    case kOpReduce: {
      std::vector<Value> parts;
      if (!PopN(2, &parts)) return false;
      Value v;
      if (!Reduce(parts[0], parts[1], &v)) return false;
      stack_.push_back(v);
      return true;
    }
    case kOpBuild: {
      // The state of an OrderedDict (torch.save keeps the state_dict's _metadata
      // there) or of a tensor; neither is needed.
      Value state;
      if (!Pop(&state)) return false;
      const Value* target = Top();
      if (target == nullptr || (target->kind != Kind::kDict && target->kind != Kind::kTensor)) {
        return Error("BUILD of something other than a dict or tensor");
      }
      return true;
    }
    case kOpBinPersId: {
      Value pid, v;
      if (!Pop(&pid) || !PersistentLoad(pid, &v)) return false;
      stack_.push_back(v);
      return true;
    }
    default:
      return Error("unsupported pickle opcode");
  }
}

bool Unpickler::Reduce(const Value& callable, const Value& args, Value* result) {
  if (callable.kind != Kind::kGlobal) {
    return Error(std::string("REDUCE of ") + KindName(callable.kind) + ", not a global");
  }
  if (args.kind != Kind::kTuple) {
    return Error(std::string("REDUCE with arguments in ") + KindName(args.kind));
  }
  const std::string name = str(callable);
  const std::vector<Value> a = sequences_[args.number];
  if (name == "collections.OrderedDict") {
    if (!a.empty()) return Error("collections.OrderedDict with arguments not supported");
    dicts_.emplace_back();
    *result = Value{.kind = Kind::kDict, .number = static_cast<int64_t>(dicts_.size() - 1)};
    return true;
  }
  if (name == "torch._utils._rebuild_tensor_v2") return RebuildTensor(a, result);
  if (name == "torch._utils._rebuild_parameter") {
    // (tensor, requires_grad, backward_hooks).
    if (a.size() != 3 || a[0].kind != Kind::kTensor) {
      return Error("_rebuild_parameter needs (tensor, requires_grad, backward_hooks)");
    }
    *result = a[0];
    return true;
  }
  return Error("callable " + name + " not supported");
}

// _rebuild_tensor_v2(storage, storage_offset, size, stride, requires_grad,
// backward_hooks[, metadata]).
bool Unpickler::RebuildTensor(const std::vector<Value>& args, Value* result) {
  if (args.size() != 6 && args.size() != 7) {
    return Error("_rebuild_tensor_v2 with " + std::to_string(args.size()) +
                 " arguments, not 6 or 7");
  }
  if (args[0].kind != Kind::kStorage) return Error("_rebuild_tensor_v2 of no storage");
  Tensor t;
  t.storage = static_cast<size_t>(args[0].number);
  if (args[1].kind != Kind::kInt || args[1].number < 0) {
    return Error("_rebuild_tensor_v2: storage offset not a non-negative int");
  }
  t.offset = args[1].number;
  if (!IntTuple(args[2], &t.size) || !IntTuple(args[3], &t.stride) ||
      t.size.size() != t.stride.size()) {
    return Error(
        "_rebuild_tensor_v2: size and stride not tuples of non-negative ints of one length");
  }
  tensors_.push_back(std::move(t));
  *result = Value{.kind = Kind::kTensor, .number = static_cast<int64_t>(tensors_.size() - 1)};
  return true;
}

// torch.save's persistent id of a storage: ('storage', storage_type, key, location, numel).
bool Unpickler::PersistentLoad(const Value& pid, Value* result) {
  const bool tuple = pid.kind == Kind::kTuple;
  const std::vector<Value> empty;
  const std::vector<Value>& p = tuple ? sequences_[pid.number] : empty;
  if (p.size() != 5 || p[0].kind != Kind::kString || str(p[0]) != "storage" ||
      p[1].kind != Kind::kGlobal || p[2].kind != Kind::kString || p[3].kind != Kind::kString ||
      p[4].kind != Kind::kInt || p[4].number < 0) {
    return Error("persistent id not ('storage', type, key, location, numel)");
  }
  storages_.push_back(Storage{.type = str(p[1]), .key = str(p[2]), .numel = p[4].number});
  *result = Value{.kind = Kind::kStorage, .number = static_cast<int64_t>(storages_.size() - 1)};
  return true;
}

bool Unpickler::Take(uint64_t n, const uint8_t** bytes) {
  if (!InBounds(pos_, n, pickle_.size())) return Error("truncated");
  *bytes = pickle_.data() + pos_;
  pos_ += n;
  return true;
}

uint64_t Unpickler::TakeLe(uint64_t n, bool* ok) {
  const uint8_t* p = nullptr;
  *ok = Take(n, &p);
  uint64_t v = 0;
  for (uint64_t i = 0; *ok && i < n; ++i) v |= uint64_t{p[i]} << (8 * i);
  return v;
}

bool Unpickler::TakeLine(std::string* line) {
  const uint8_t* start = pickle_.data() + pos_;
  const void* newline = std::memchr(start, '\n', pickle_.size() - pos_);
  if (newline == nullptr) return Error("truncated (no newline)");
  const uint64_t length = static_cast<const uint8_t*>(newline) - start;
  line->assign(reinterpret_cast<const char*>(start), length);
  pos_ += length + 1;
  return true;
}

bool Unpickler::Pop(Value* v) {
  if (Available() == 0) return Error("stack underflow");
  *v = stack_.back();
  stack_.pop_back();
  return true;
}

bool Unpickler::PopN(size_t n, std::vector<Value>* items) {
  if (Available() < n) return Error("stack underflow");
  items->assign(stack_.end() - static_cast<std::ptrdiff_t>(n), stack_.end());
  stack_.resize(stack_.size() - n);
  return true;
}

bool Unpickler::PopMark(std::vector<Value>* items) {
  if (marks_.empty()) return Error("no MARK");
  const size_t mark = marks_.back();
  marks_.pop_back();
  items->assign(stack_.begin() + static_cast<std::ptrdiff_t>(mark), stack_.end());
  stack_.resize(mark);
  return true;
}

Value Unpickler::Add(std::string s, Kind kind) {
  strings_.push_back(std::move(s));
  return Value{.kind = kind, .number = static_cast<int64_t>(strings_.size() - 1)};
}

Value Unpickler::Add(std::vector<Value> items, Kind kind) {
  sequences_.push_back(std::move(items));
  return Value{.kind = kind, .number = static_cast<int64_t>(sequences_.size() - 1)};
}

bool Unpickler::IntTuple(const Value& v, std::vector<int64_t>* out) const {
  if (v.kind != Kind::kTuple) return false;
  out->clear();
  for (const Value& item : sequences_[v.number]) {
    if (item.kind != Kind::kInt || item.number < 0) return false;
    out->push_back(item.number);
  }
  return true;
}

// ---------------------------------------------------------------------------
// Tensors: from storage bytes to row-major floats.

float Float32(const uint8_t* p) { return std::bit_cast<float>(Le32(p)); }
float Float64(const uint8_t* p) { return static_cast<float>(std::bit_cast<double>(Le64(p))); }
// IEEE 754 binary16, exactly.
float Float16(const uint8_t* p) {
  const uint32_t h = Le16(p);
  const uint32_t sign = (h & 0x8000) << 16;
  const uint32_t exponent = (h >> 10) & 0x1f;
  const uint32_t mantissa = h & 0x3ff;
  if (exponent == 0) {  // Zero or subnormal: mantissa * 2^-24.
    const float magnitude = static_cast<float>(mantissa) * 0x1p-24f;
    return sign != 0 ? -magnitude : magnitude;
  }
  if (exponent == 0x1f) return std::bit_cast<float>(sign | 0x7f800000 | mantissa << 13);
  return std::bit_cast<float>(sign | (exponent + 112) << 23 | mantissa << 13);
}

struct StorageType {
  const char* name;
  uint64_t element_size;
  float (*decode)(const uint8_t*);
};
constexpr StorageType kStorageTypes[] = {
    {"torch.FloatStorage", 4, Float32},
    {"torch.DoubleStorage", 8, Float64},
    {"torch.HalfStorage", 2, Float16},
};

std::string Dims(const std::vector<int64_t>& dims) {
  std::string s = "[";
  for (size_t i = 0; i < dims.size(); ++i) s += (i > 0 ? ", " : "") + std::to_string(dims[i]);
  return s + "]";
}

// Gathers tensor `t` named `name` from its storage in `zip` (entries under `prefix`).
bool ReadTensor(const Unpickler& unpickler, const Tensor& t, const std::string& name,
                const ZipArchive& zip, const std::string& prefix, NamedTensor* out,
                std::string* error) {
  const std::string where = "tensor '" + name + "': ";
  const Storage& storage = unpickler.storage(t);
  const StorageType* type = nullptr;
  for (const StorageType& candidate : kStorageTypes) {
    if (storage.type == candidate.name) type = &candidate;
  }
  if (type == nullptr) {
    return Fail(error, where + "storage type " + storage.type +
                           " not supported (only Float, Double and Half storages)");
  }
  const std::string entry_name = prefix + "data/" + storage.key;
  const ZipEntry* entry = zip.Find(entry_name);
  if (entry == nullptr) {
    return Fail(error,
                where + "storage '" + storage.key + "' (" + entry_name + ") is not in the archive");
  }
  uint64_t storage_bytes = 0;
  if (!CheckedMul(storage.numel, type->element_size, &storage_bytes) ||
      entry->size != storage_bytes) {
    return Fail(error, where + "storage '" + storage.key + "' has " + std::to_string(entry->size) +
                           " bytes, not " + std::to_string(storage.numel) + " elements of " +
                           std::to_string(type->element_size));
  }

  // Dimensions of size 1 take no stride; the others must stay inside the storage.
  std::vector<int64_t> stride = t.stride;
  for (size_t d = 0; d < t.size.size(); ++d) {
    if (t.size[d] == 1) stride[d] = 0;
  }
  int64_t numel = 1;
  int64_t last = t.offset;
  bool fits = CheckedRangeProduct(t.size, &numel);
  for (size_t d = 0; fits && numel > 0 && d < t.size.size(); ++d) {
    int64_t reach = 0;
    fits = CheckedMul(t.size[d] - 1, stride[d], &reach) && CheckedAdd(last, reach, &last);
  }
  if (!fits || numel > storage.numel || (numel > 0 && last >= storage.numel)) {
    return Fail(error, where + "size " + Dims(t.size) + ", stride " + Dims(t.stride) +
                           " and offset " + std::to_string(t.offset) + " exceed storage '" +
                           storage.key + "' of " + std::to_string(storage.numel) + " elements");
  }

  std::vector<uint8_t> inflated;
  std::span<const uint8_t> bytes;
  if (!zip.Read(*entry, &inflated, &bytes, error)) return Fail(error, where + *error);

  out->name = name;
  out->shape = t.size;
  out->data.resize(static_cast<size_t>(numel));
  if (numel == 0) return true;
  const uint8_t* base = bytes.data();
  const uint64_t element_size = type->element_size;
  bool contiguous = true;
  int64_t expected = 1;
  for (size_t d = t.size.size(); d-- > 0;) {
    contiguous &= t.size[d] == 1 || stride[d] == expected;
    expected *= t.size[d];
  }
  if (contiguous) {
    for (int64_t i = 0; i < numel; ++i) {
      out->data[i] = type->decode(base + (t.offset + i) * element_size);
    }
    return true;
  }
  // Row-major walk over the index, last dimension fastest.
  std::vector<int64_t> index(t.size.size(), 0);
  int64_t at = t.offset;
  for (int64_t i = 0; i < numel; ++i) {
    out->data[i] = type->decode(base + at * element_size);
    for (size_t d = t.size.size(); d-- > 0;) {
      at += stride[d];
      if (++index[d] < t.size[d]) break;
      at -= stride[d] * t.size[d];
      index[d] = 0;
    }
  }
  return true;
}

std::string KeyList(const Unpickler& unpickler, const std::vector<std::pair<Value, Value>>& dict) {
  std::string keys;
  for (const auto& [k, v] : dict) {
    if (!keys.empty()) keys += ", ";
    keys += k.kind == Kind::kString ? unpickler.str(k) : std::string("<") + KindName(k.kind) + ">";
  }
  return keys.empty() ? "none" : keys;
}

// The value under string key `key` in `dict` (the last one, as in Python); nullptr if none.
const Value* Lookup(const Unpickler& unpickler, const std::vector<std::pair<Value, Value>>& dict,
                    const std::string& key) {
  const Value* found = nullptr;
  for (const auto& [k, v] : dict) {
    if (k.kind == Kind::kString && unpickler.str(k) == key) found = &v;
  }
  return found;
}

// The first 14 bytes of a legacy (pre-zip) torch.save file: protocol 2, then the
// magic number 0x1950a86a20f9469cfc6c as a LONG1.
constexpr uint8_t kLegacyMagic[] = {0x80, 0x02, 0x8a, 0x0a, 0x6c, 0xfc, 0x9c,
                                    0x46, 0xf9, 0x20, 0x6a, 0xa8, 0x50, 0x19};

}  // namespace

bool ReadPthStateDictFromBytes(std::span<const uint8_t> bytes, std::vector<NamedTensor>* out,
                               std::string* error, const std::string& key) {
  out->clear();
  if (bytes.empty()) return Fail(error, "empty file");
  if (bytes.size() >= sizeof(kLegacyMagic) &&
      std::memcmp(bytes.data(), kLegacyMagic, sizeof(kLegacyMagic)) == 0) {
    return Fail(error,
                "legacy torch.save format (PyTorch < 1.6 or _use_new_zipfile_serialization=False) "
                "not supported: load and save it again with PyTorch >= 1.6");
  }
  ZipArchive zip;
  if (!zip.Open(bytes, error)) return false;

  // PyTorch puts every record under one folder, named after the file when saved.
  std::string prefix;
  for (const ZipEntry& entry : zip.entries()) {
    const size_t slash = entry.name.find('/');
    if (slash != std::string::npos && slash > 0 && entry.name.substr(slash) == "/data.pkl") {
      prefix = entry.name.substr(0, slash + 1);
      break;
    }
  }
  if (prefix.empty()) {
    return Fail(error, "no <archive>/data.pkl in the zip archive (not a torch.save checkpoint)");
  }
  std::vector<uint8_t> inflated;
  std::span<const uint8_t> contents;
  if (const ZipEntry* byteorder = zip.Find(prefix + "byteorder"); byteorder != nullptr) {
    if (!zip.Read(*byteorder, &inflated, &contents, error)) return false;
    const std::string order(contents.begin(), contents.end());
    if (order != "little") return Fail(error, "byteorder '" + order + "' not supported");
  }
  if (!zip.Read(*zip.Find(prefix + "data.pkl"), &inflated, &contents, error)) return false;
  Unpickler unpickler(contents);
  Value top;
  if (!unpickler.Run(&top, error)) return false;

  if (top.kind != Kind::kDict) {
    return Fail(error, std::string("data.pkl holds ") + KindName(top.kind) + ", not a dict");
  }
  const auto& top_dict = unpickler.dict(top);
  const Value* chosen = &top;
  std::string where = "the state_dict";
  if (!key.empty()) {
    chosen = Lookup(unpickler, top_dict, key);
    if (chosen == nullptr) {
      return Fail(error, "no entry '" + key +
                             "' in the checkpoint; its keys: " + KeyList(unpickler, top_dict));
    }
    if (chosen->kind != Kind::kDict) {
      return Fail(error, "entry '" + key + "' is " + KindName(chosen->kind) + ", not a state_dict");
    }
    where = "state_dict '" + key + "'";
  } else if (const Value* policy = Lookup(unpickler, top_dict, "policy_model");
             policy != nullptr && policy->kind == Kind::kDict) {
    chosen = policy;
    where = "state_dict 'policy_model'";
  }

  std::vector<NamedTensor> tensors;
  std::unordered_set<std::string> names;
  for (const auto& [k, v] : unpickler.dict(*chosen)) {
    if (k.kind != Kind::kString) {
      return Fail(error, where + " has a key that is " + KindName(k.kind) + ", not a string");
    }
    const std::string& name = unpickler.str(k);
    if (v.kind != Kind::kTensor) {
      std::string message =
          "entry '" + name + "' of " + where + " is " + KindName(v.kind) + ", not a tensor";
      if (chosen == &top) {
        message += " (a training checkpoint? pass the key of its state_dict; keys: " +
                   KeyList(unpickler, top_dict) + ")";
      }
      return Fail(error, message);
    }
    if (!names.insert(name).second) return Fail(error, "tensor '" + name + "' twice in " + where);
    tensors.emplace_back();
    if (!ReadTensor(unpickler, unpickler.tensor(v), name, zip, prefix, &tensors.back(), error)) {
      return false;
    }
  }
  out->swap(tensors);
  return true;
}

bool ReadPthStateDict(const std::string& path, std::vector<NamedTensor>* out, std::string* error,
                      const std::string& key) {
  out->clear();
  std::vector<uint8_t> bytes;
  if (!ReadFileBytes(path, &bytes, error)) return false;
  if (!ReadPthStateDictFromBytes(bytes, out, error, key)) return Fail(error, path + ": " + *error);
  return true;
}

}  // namespace ariadne::model_io
