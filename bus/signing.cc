#include "bus/signing.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <fstream>

namespace graspflow::bus {

namespace {
int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

Result<CommandKey> CommandKey::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return Status::error(path + ": cannot read the key file (graspflow keygen FILE writes one)");
  }
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  if (line.size() % 2 != 0) {
    return Status::error(path + ":1: the key must be an even number of hexadecimal digits");
  }
  std::vector<uint8_t> bytes;
  for (size_t i = 0; i < line.size(); i += 2) {
    const int hi = hex_digit(line[i]), lo = hex_digit(line[i + 1]);
    if (hi < 0 || lo < 0) {
      return Status::error(path + ":1:" + std::to_string(i + 1) + ": not a hexadecimal digit");
    }
    bytes.push_back(static_cast<uint8_t>(hi * 16 + lo));
  }
  if (bytes.size() < 32) {
    return Status::error(path + ":1: the key has " + std::to_string(bytes.size()) +
            " bytes; at least 32 are needed (graspflow keygen FILE writes one)");
  }
  return CommandKey(std::move(bytes));
}

Result<std::string> CommandKey::generate_file_text() {
  uint8_t bytes[32];
  if (RAND_bytes(bytes, sizeof bytes) != 1) return Status::error("the system's random source failed");
  static const char* digits = "0123456789abcdef";
  std::string text;
  for (uint8_t b : bytes) {
    text += digits[b >> 4];
    text += digits[b & 15];
  }
  return text + "\n";
}

Mac CommandKey::mac(const void* data, size_t size) const {
  Mac out{};
  unsigned int len = 0;
  HMAC(EVP_sha256(), bytes_.data(), static_cast<int>(bytes_.size()), static_cast<const unsigned char*>(data), size,
       out.data(), &len);
  return out;
}

bool CommandKey::equal(const Mac& a, const uint8_t* b) { return CRYPTO_memcmp(a.data(), b, a.size()) == 0; }

}  // namespace graspflow::bus
