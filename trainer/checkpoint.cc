#include "trainer/checkpoint.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "model_io/model_writer.h"

namespace ariadne::trainer {
namespace {

// Format 3: the whole configuration is compared on resume, every counter is
// range-checked and the file ends with a checksum of all bytes before it
// (WeightsChecksum, as model files). Older formats are refused: they carry
// no checksum, so nothing proves they are whole.
constexpr char kMagic[] = "ARIADNE-CHECKPOINT 3\n";
constexpr size_t kMagicPrefix = sizeof("ARIADNE-CHECKPOINT ") - 1;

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

// Empty when every counter is in range; else the first field that is not.
std::string CheckProgress(const TrainingProgress& p, uint64_t clone_done, int64_t sac_iterations,
                          const DiscreteSac::State& s) {
  constexpr int64_t kMaxCount = int64_t(1) << 48;  // Far past any run, far below overflow.
  auto count = [&](const char* name, int64_t v) {
    return v >= 0 && v <= kMaxCount ? std::string() : std::string(name) + " is out of range";
  };
  for (const std::string& m :
       {count("episodes", p.episodes), count("decisions", p.decisions),
        count("iterations", p.iterations), count("SAC iterations", sac_iterations)}) {
    if (!m.empty()) return m;
  }
  if (!(p.seconds >= 0.0 && p.seconds < 1e10)) return "the training time is out of range";
  if (clone_done > 1) return "the warm start's flag is neither 0 nor 1";
  if (!(p.best_eval_length > 0.0)) return "the best evaluation length is not positive";
  for (const Adam* a :
       {&s.policy_adam, &s.critic1_adam, &s.critic2_adam, &s.alpha_adam, &s.clone_adam}) {
    if (a->steps() < 0 || a->steps() > kMaxCount)
      return "an optimiser's step count is out of range";
  }
  if (!std::isfinite(s.log_alpha[0])) return "the temperature is not finite";
  return {};
}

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
  w.U64(WeightsChecksum(w.bytes()));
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

bool ReadCheckpoint(const std::string& path, const TrainConfig& config, Checkpoint* checkpoint,
                    DiscreteSac* sac, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!model_io::ReadFileBytes(path, &bytes, error)) return false;
  if (bytes.size() < kMagicPrefix || std::memcmp(bytes.data(), kMagic, kMagicPrefix) != 0) {
    *error = path + " is not an ariadne-train checkpoint";
    return false;
  }
  if (bytes.size() < sizeof kMagic - 1 + sizeof(uint64_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof kMagic - 1) != 0) {
    *error = path + " is a checkpoint of another format (this trainer reads format 3)";
    return false;
  }
  const size_t body = bytes.size() - sizeof(uint64_t);
  uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, sizeof stored);
  if (stored != WeightsChecksum(std::span<const uint8_t>(bytes.data(), body))) {
    *error = path + " is corrupt: its checksum does not match its contents";
    return false;
  }
  bytes.resize(body);
  Reader r(bytes);
  char magic[sizeof kMagic - 1];
  r.Bytes(magic, sizeof magic);
  Checkpoint c;
  c.config_name = r.String();
  if (r.ok() && c.config_name != config.name) {
    *error = "checkpoint " + path + " was made with config '" + c.config_name + "', not '" +
             config.name + "'";
    return false;
  }
  c.config_json = r.String();
  if (r.ok()) {
    const std::vector<std::string> diff = ConfigDifferences(c.config_json, config.ToJson());
    if (!diff.empty()) {
      std::string list;
      for (const std::string& d : diff) list += "\n  " + d;
      *error = "checkpoint " + path +
               " was made with another configuration (checkpoint -> "
               "command line):" +
               list;
      return false;
    }
  }
  c.seed = r.U64();
  c.progress.episodes = int64_t(r.U64());
  c.progress.decisions = int64_t(r.U64());
  c.progress.iterations = int64_t(r.U64());
  c.progress.seconds = r.F64();
  const uint64_t clone_done = r.U64();
  c.progress.clone_done = clone_done != 0;
  const int64_t sac_iterations = int64_t(r.U64());
  c.progress.best_eval_length = r.F64();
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
  // The checksum proves the file whole, not that a writer was sane.
  const std::string field = CheckProgress(c.progress, clone_done, sac_iterations, s);
  if (!field.empty()) {
    *error = path + ": " + field;
    return false;
  }
  std::istringstream rng_text(c.rng);
  std::mt19937_64 rng;
  if (!(rng_text >> rng)) {
    *error = path + ": the random generator's state does not parse";
    return false;
  }
  sac->set_iterations(sac_iterations);
  *checkpoint = c;
  return true;
}

}  // namespace ariadne::trainer
