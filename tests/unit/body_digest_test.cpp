// The Idempotency-Key body digest against published SHA-256 test vectors (FIPS 180-2), and the
// comparison with records that kept the older 64-bit FNV-1a digest.
#include <gtest/gtest.h>

#include <string>

#include "server/body_digest.h"

namespace specula::server {
namespace {

TEST(BodyDigestTest, Sha256OfTheStandardVectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(BodyDigestTest, OldRecordsAreComparedByTheirOwnDigest) {
  const BodyDigest body = digestBody("{\"image\":1}"), other = digestBody("{\"image\":2}");
  // The digest of "" is the offset basis the earlier records were written with (1469598103934665603,
  // a digit short of FNV's 14695981039346656037: kept, or they would no longer match).
  EXPECT_EQ(digestBody("").fnv1a, "14650fb0739d0383");
  // A record of either kind comes back as it was stored.
  const BodyDigest stored = digestFromStore(storedDigest(body));
  EXPECT_EQ(stored.sha256, body.sha256);
  EXPECT_TRUE(stored.fnv1a.empty());
  EXPECT_TRUE(sameBody(stored, body));
  EXPECT_FALSE(sameBody(stored, other));
  const BodyDigest legacy = digestFromStore(body.fnv1a);  // a record written before SHA-256
  EXPECT_TRUE(sameBody(legacy, body));
  EXPECT_FALSE(sameBody(legacy, other));
  EXPECT_FALSE(sameBody(digestFromStore("garbage"), body));
}

}  // namespace
}  // namespace specula::server
