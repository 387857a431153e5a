#include "trainer/checkpoint.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "model_io/model_writer.h"

namespace ariadne::trainer {
namespace {

// Format 2 added best_eval_length; format 1 files are still read (older or equal).
constexpr char kMagic[] = "ARIADNE-CHECKPOINT 2\n";
constexpr char kMagicVersion1[] = "ARIADNE-CHECKPOINT 1\n";

class Writer {
 public:
  void Bytes(const void* data, size_t size) {
    const auto* p = static_cast<const uint8_t*>(data);
    out_.insert(out_.end(), p, p + size);
  }
  void U64(uint64_t v) { Bytes(&v, sizeof v); }
  void F64(double v) { Bytes(&v, sizeof v); }
  void String(const std::string& s) {
    U64(s.size());
    Bytes(s.data(), s.size());
  }
  void Floats(const std::vector<float>& v) {
    U64(v.size());
    Bytes(v.data(), v.size() * sizeof(float));
  }
  const std::vector<uint8_t>& bytes() const { return out_; }

 private:
  std::vector<uint8_t> out_;
};

class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& bytes) : bytes_(bytes) {}
  bool Bytes(void* data, size_t size) {
    if (size > bytes_.size() - at_) return ok_ = false;
    std::memcpy(data, bytes_.data() + at_, size);
    at_ += size;
    return true;
  }
  uint64_t U64() {
    uint64_t v = 0;
    Bytes(&v, sizeof v);
    return v;
  }
  double F64() {
    double v = 0;
    Bytes(&v, sizeof v);
    return v;
  }
  std::string String() {
    const uint64_t size = U64();
    if (!ok_ || size > bytes_.size() - at_) {
      ok_ = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(bytes_.data() + at_), size);
    at_ += size;
    return s;
  }
  // Reads a float vector that must hold exactly `expected` values.
  void Floats(std::vector<float>* v, size_t expected) {
    const uint64_t size = U64();
    if (!ok_ || size != expected || size > (bytes_.size() - at_) / sizeof(float)) {
      ok_ = false;
      return;
    }
    v->resize(size);
    Bytes(v->data(), size * sizeof(float));
  }
  bool ok() const { return ok_; }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  const std::vector<uint8_t>& bytes_;
  size_t at_ = 0;
  bool ok_ = true;
};

void WriteAdam(Writer& w, const Adam& adam) {
  w.U64(uint64_t(adam.steps()));
  w.Floats(adam.first_moment());
  w.Floats(adam.second_moment());
}

void ReadAdam(Reader& r, Adam* adam) {
  adam->set_steps(int64_t(r.U64()));
  const size_t size = adam->first_moment().size();
  r.Floats(&adam->first_moment(), size);
  r.Floats(&adam->second_moment(), size);
}

}  // namespace

bool WriteCheckpoint(const std::string& path, const Checkpoint& checkpoint, const DiscreteSac& sac,
                     std::string* error) {
  Writer w;
  w.Bytes(kMagic, sizeof kMagic - 1);
  w.String(checkpoint.config_name);
  w.String(checkpoint.config_json);
  w.U64(checkpoint.seed);
  const TrainingProgress& p = checkpoint.progress;
  w.U64(uint64_t(p.episodes));
  w.U64(uint64_t(p.decisions));
  w.U64(uint64_t(p.iterations));
  w.F64(p.seconds);
  w.U64(p.clone_done ? 1 : 0);
  w.U64(uint64_t(sac.iterations()));  // The warm start's critic fits count too (target copies).
  w.F64(p.best_eval_length);
  w.String(checkpoint.rng);
  const DiscreteSac::State& s = sac.state();
  for (const auto* v : {&s.policy, &s.critic1, &s.critic2, &s.target1, &s.target2, &s.log_alpha}) {
    w.Floats(*v);
  }
  for (const Adam* a : {&s.policy_adam, &s.critic1_adam, &s.critic2_adam, &s.alpha_adam,
                        &s.clone_adam}) {
    WriteAdam(w, *a);
  }
  const std::string temporary = path + ".tmp";
  if (!model_io::WriteFileBytes(temporary, w.bytes(), error)) return false;
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    *error = "cannot move " + temporary + " to " + path + ": " + ec.message();
    return false;
  }
  return true;
}

bool ReadCheckpoint(const std::string& path, const std::string& config_name,
                    Checkpoint* checkpoint, DiscreteSac* sac, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!model_io::ReadFileBytes(path, &bytes, error)) return false;
  Reader r(bytes);
  char magic[sizeof kMagic - 1];
  if (!r.Bytes(magic, sizeof magic) || (std::memcmp(magic, kMagic, sizeof magic) != 0 &&
                                         std::memcmp(magic, kMagicVersion1, sizeof magic) != 0)) {
    *error = path + " is not an ariadne-train checkpoint (or of a newer format)";
    return false;
  }
  const bool version1 = std::memcmp(magic, kMagicVersion1, sizeof magic) == 0;
  Checkpoint c;
  c.config_name = r.String();
  if (r.ok() && c.config_name != config_name) {
    *error = "checkpoint " + path + " was made with config '" + c.config_name + "', not '" +
             config_name + "'";
    return false;
  }
  c.config_json = r.String();
  c.seed = r.U64();
  c.progress.episodes = int64_t(r.U64());
  c.progress.decisions = int64_t(r.U64());
  c.progress.iterations = int64_t(r.U64());
  c.progress.seconds = r.F64();
  c.progress.clone_done = r.U64() != 0;
  const int64_t sac_iterations = int64_t(r.U64());
  if (!version1) c.progress.best_eval_length = r.F64();
  c.rng = r.String();
  DiscreteSac::State& s = sac->state();
  for (auto* v : {&s.policy, &s.critic1, &s.critic2, &s.target1, &s.target2, &s.log_alpha}) {
    r.Floats(v, v->size());
  }
  for (Adam* a : {&s.policy_adam, &s.critic1_adam, &s.critic2_adam, &s.alpha_adam,
                  &s.clone_adam}) {
    ReadAdam(r, a);
  }
  if (!r.ok() || !r.at_end()) {
    *error = path + " is truncated or does not match this configuration's network sizes";
    return false;
  }
  sac->set_iterations(sac_iterations);
  *checkpoint = c;
  return true;
}

}  // namespace ariadne::trainer
