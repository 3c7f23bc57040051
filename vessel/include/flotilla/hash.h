// The project's one hash (FNV-1a, 64 bits) and one mixer (SplitMix64): fingerprints of files and
// checkpoints, and counter-based random numbers. Header-only: every layer may use them.
#ifndef FLOTILLA_HASH_H_
#define FLOTILLA_HASH_H_

#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>

namespace flotilla {

class Fnv1a {
 public:
  static constexpr uint64_t kOffset = 14695981039346656037ull, kPrime = 1099511628211ull;
  explicit Fnv1a(uint64_t start = kOffset) : h_(start) {}
  Fnv1a& Add(std::string_view bytes) {
    for (char c : bytes) h_ = (h_ ^ static_cast<unsigned char>(c)) * kPrime;
    return *this;
  }
  uint64_t value() const { return h_; }
  std::string hex() const;  // 16 lowercase hex digits

 private:
  uint64_t h_;
};

inline std::string Fnv1a::hex() const {
  static const char digits[] = "0123456789abcdef";
  std::string text(16, '0');
  for (int i = 0; i < 16; ++i) text[static_cast<size_t>(i)] = digits[(h_ >> (60 - 4 * i)) & 0xf];
  return text;
}

inline uint64_t Fnv1a64(std::string_view bytes) { return Fnv1a().Add(bytes).value(); }

// of a file's bytes, as hex ("" when it cannot be read): which version of a scene a run came from
inline std::string FileFnv1a(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  Fnv1a h;
  char buffer[65536];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) h.Add(std::string_view(buffer, static_cast<size_t>(in.gcount())));
  return in.bad() ? "" : h.hex();
}

// SplitMix64's finaliser of x + golden ratio: a bijective, well-mixed function of a counter
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace flotilla

#endif  // FLOTILLA_HASH_H_
