// Building blocks of the scene loader: base64, data URIs, did-you-mean, pointers (asset files: asset_file_test.cpp).
#include <gtest/gtest.h>

#include <limits>

#include "api/base64.h"
#include "api/data_uri.h"
#include "api/did_you_mean.h"
#include "api/json_reader.h"

using namespace specula::api;

namespace {

std::vector<unsigned char> bytesOf(std::string_view s) { return {s.begin(), s.end()}; }

std::optional<std::vector<unsigned char>> decode(std::string_view s, std::string* errorOut = nullptr) {
  std::string error;
  auto out = decodeBase64(s, error);
  if (errorOut) *errorOut = error;
  return out;
}

}  // namespace

TEST(SceneLoaderBase64, EncodesRfc4648TestVectors) {
  EXPECT_EQ(encodeBase64(bytesOf("")), "");
  EXPECT_EQ(encodeBase64(bytesOf("f")), "Zg==");
  EXPECT_EQ(encodeBase64(bytesOf("fo")), "Zm8=");
  EXPECT_EQ(encodeBase64(bytesOf("foo")), "Zm9v");
  EXPECT_EQ(encodeBase64(bytesOf("foob")), "Zm9vYg==");
  EXPECT_EQ(encodeBase64(bytesOf("fooba")), "Zm9vYmE=");
  EXPECT_EQ(encodeBase64(bytesOf("foobar")), "Zm9vYmFy");
}

TEST(SceneLoaderBase64, DecodesRfc4648TestVectorsAndAllByteValues) {
  EXPECT_EQ(decode("Zg==").value(), bytesOf("f"));
  EXPECT_EQ(decode("Zm8=").value(), bytesOf("fo"));
  EXPECT_EQ(decode("Zm9vYmFy").value(), bytesOf("foobar"));
  std::vector<unsigned char> all;
  for (int i = 0; i < 256; ++i) all.push_back(static_cast<unsigned char>(i));
  EXPECT_EQ(decode(encodeBase64(all)).value(), all);
}

TEST(SceneLoaderBase64, RejectsMalformedInputWithReason) {
  std::string error;
  EXPECT_FALSE(decode("", &error));
  EXPECT_NE(error.find("no data"), std::string::npos);
  EXPECT_FALSE(decode("Zm9", &error));
  EXPECT_NE(error.find("not a multiple of 4"), std::string::npos);
  EXPECT_FALSE(decode("Zm9*", &error));
  EXPECT_NE(error.find("'*' at offset 3"), std::string::npos);
  EXPECT_FALSE(decode("Zm\n9v", &error));  // no whitespace, not even line breaks
  EXPECT_FALSE(decode("Zm=v", &error));    // '=' only at the end
  EXPECT_NE(error.find("padding '=' at offset 2"), std::string::npos);
  EXPECT_FALSE(decode("Z===", &error));
  EXPECT_FALSE(decode("====", &error));
  EXPECT_FALSE(decode("Zh==", &error));    // 'h' leaves non-zero bits below the byte
  EXPECT_NE(error.find("non-zero padding bits"), std::string::npos);
  EXPECT_FALSE(decode("Zm9=", &error));
  EXPECT_FALSE(decode("Zm-v", &error));    // base64url alphabet is not accepted
}

TEST(SceneLoaderDataUri, ParsesBase64ImageUris) {
  std::string error;
  auto uri = parseImageDataUri("data:image/png;base64,Zm9v", error);
  ASSERT_TRUE(uri) << error;
  EXPECT_EQ(uri->mediaType, "image/png");
  EXPECT_EQ(uri->bytes, bytesOf("foo"));
  EXPECT_TRUE(parseImageDataUri("DATA:Image/JPEG;BASE64,Zm9v", error));  // scheme and type are case-insensitive
  EXPECT_TRUE(parseImageDataUri("data:image/x-exr;base64,Zm9v", error));
}

TEST(SceneLoaderDataUri, RejectsOtherUris) {
  std::string error;
  EXPECT_FALSE(parseImageDataUri("http://example.com/a.png", error));
  EXPECT_NE(error.find("must be a data URI"), std::string::npos);
  EXPECT_FALSE(parseImageDataUri("data:image/png;base64", error));
  EXPECT_NE(error.find("no ','"), std::string::npos);
  EXPECT_FALSE(parseImageDataUri("data:image/png,rawbytes", error));
  EXPECT_NE(error.find("only base64"), std::string::npos);
  EXPECT_FALSE(parseImageDataUri("data:text/plain;base64,Zm9v", error));
  EXPECT_NE(error.find("unsupported media type \"text/plain\""), std::string::npos);
  EXPECT_NE(error.find("image/png"), std::string::npos);
  EXPECT_FALSE(parseImageDataUri("data:image/png;base64,Zm9v!", error));
  EXPECT_NE(error.find("invalid base64"), std::string::npos);
}

TEST(SceneLoaderDidYouMean, EditDistanceCountsTranspositionsAsOneEdit) {
  EXPECT_EQ(editDistance("reflect", "reflect"), 0);
  EXPECT_EQ(editDistance("refelct", "reflect"), 1);  // "el" <-> "le" is one transposition
  EXPECT_EQ(editDistance("raduis", "radius"), 1);
  EXPECT_EQ(editDistance("colour", "color"), 1);
  EXPECT_EQ(editDistance("Color", "color"), 0);
  EXPECT_EQ(editDistance("", "abc"), 3);
}

TEST(SceneLoaderDidYouMean, SuggestsOnlyCloseNames) {
  const std::vector<std::string> keys = {"color", "specular", "shininess", "reflect", "transmit"};
  EXPECT_EQ(closestMatch("refelct", keys).value_or(""), "reflect");
  EXPECT_EQ(closestMatch("colour", keys).value_or(""), "color");
  EXPECT_FALSE(closestMatch("roughness", keys));
  EXPECT_FALSE(closestMatch("x", {"y"}));  // a one-letter word is close to everything
  EXPECT_EQ(suggestionSuffix("refelct", keys), " (did you mean \"reflect\"?)");
  EXPECT_EQ(suggestionSuffix("zzz", {"a", "b"}), " (expected one of: a, b)");
  EXPECT_EQ(suggestionSuffix("zzz", {}, "defined materials", "no materials are defined"),
            " (no materials are defined)");
}

TEST(SceneLoaderJsonPointer, EscapesTildeAndSlash) {
  EXPECT_EQ(escapePointerToken("a/b~c"), "a~1b~0c");
  EXPECT_EQ(escapePointerToken("~1"), "~01");
  EXPECT_EQ(escapePointerToken("plain"), "plain");
}

TEST(SceneLoaderJsonPointer, DescribesValuesShortly) {
  EXPECT_EQ(describeJson(nlohmann::json("abc")), "\"abc\"");
  EXPECT_EQ(describeJson(nlohmann::json(true)), "true");
  EXPECT_EQ(describeJson(nlohmann::json(-1)), "-1");
  EXPECT_EQ(describeJson(nlohmann::json::parse("[1,2]")), "[1,2]");
  EXPECT_EQ(describeJson(nlohmann::json(std::numeric_limits<double>::infinity())), "inf");
  EXPECT_LE(describeJson(nlohmann::json(std::string(1000, 'a'))).size(), 70u);
  nlohmann::json deep = 1;
  for (int i = 0; i < 200; ++i) deep = nlohmann::json::array({deep});
  EXPECT_EQ(describeJson(deep), "[[[[...]]]]");
  EXPECT_EQ(formatNumber(180), "180");
  EXPECT_EQ(formatNumber(0.001), "0.001");
}

