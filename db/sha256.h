// SHA-256 (FIPS 180-4), the hash behind run identity and content-addressed artifacts, computed
// by OpenSSL's EVP interface. Checked against the NIST example vectors in
// tests/db/sha256_test.cpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

struct evp_md_ctx_st;

namespace chuteflow::db {

/// Incremental SHA-256: update() any number of times, then digest() once.
class Sha256 {
 public:
  using Digest = std::array<std::uint8_t, 32>;

  Sha256();
  void update(std::span<const std::byte> bytes);
  void update(std::string_view text);
  /// Finishes the hash; the object must not be updated afterwards.
  Digest digest();
  /// digest() as 64 lower-case hex digits.
  std::string hex_digest();

 private:
  struct FreeContext {
    void operator()(evp_md_ctx_st* context) const;
  };
  std::unique_ptr<evp_md_ctx_st, FreeContext> context_;
};

/// The SHA-256 of the bytes as 64 lower-case hex digits.
std::string sha256_hex(std::span<const std::byte> bytes);
std::string sha256_hex(std::string_view text);

}  // namespace chuteflow::db
