// File references that try to leave the asset folder, and bad data URIs. The server's asset folder
// is a temporary one (see hostile_env.cpp): it holds grid.png, a truncated PNG, a text file, a
// FIFO, a folder, and symlinks to a secret file, to a folder and to /dev/zero outside it.
#include <cstdint>
#include <fstream>
#include <iterator>

#include "api/base64.h"
#include "server/hostile/hostile_case.h"

namespace specula::test::hostile {

using nlohmann::json;

namespace {

// A material whose colour is the image texture "t" given by `key` ("file" or "data") = `value`.
Mutation texture(const std::string& key, std::function<std::string(const CaseContext&)> value) {
  return [key, value = std::move(value)](json& s, const CaseContext& ctx) {
    s["textures"] = {{"t", {{"type", "image"}, {key, value(ctx)}}}};
    s["objects"][0]["material"]["color"] = "t";
  };
}

HostileCase fileCase(std::string name, std::function<std::string(const CaseContext&)> path) {
  return sceneCase(std::move(name), "asset-paths", texture("file", std::move(path)), "/textures/t/file");
}

HostileCase fileCase(std::string name, const std::string& path) {
  return fileCase(std::move(name), [path](const CaseContext&) { return path; });
}

HostileCase meshFileCase(std::string name, std::string path) {
  return sceneCase(std::move(name), "asset-paths",
                   [path = std::move(path)](json& s, const CaseContext&) {
                     s["objects"][0] = {{"type", "mesh"}, {"file", path}, {"material", {{"color", 0.5}}}};
                   },
                   "/objects/0/file");
}

HostileCase dataCase(std::string name, std::function<std::string()> uri) {
  return sceneCase(std::move(name), "data-uris",
                   texture("data", [uri = std::move(uri)](const CaseContext&) { return uri(); }),
                   "/textures/t/data");
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string gridPng() { return readFile(std::string(SPECULA_SOURCE_DIR) + "/scenes/assets/grid.png"); }

std::string base64(const std::string& bytes) {
  return api::encodeBase64(std::vector<unsigned char>(bytes.begin(), bytes.end()));
}

uint32_t crc32(const std::string& bytes) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string be32(uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string chunk(const std::string& type, const std::string& data) {
  return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
}

// A well-formed PNG header announcing width x height RGB pixels, with one tiny IDAT: decoding it
// in full would need width x height x 3 bytes.
std::string pngDeclaring(uint32_t width, uint32_t height) {
  const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x02\x00\x00\x00", 5);
  const std::string idat("\x78\x9c\x63\x00\x00\x00\x01\x00\x01", 9);  // zlib of one zero byte
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", idat) + chunk("IEND", "");
}

}  // namespace

std::vector<HostileCase> assetCases() {
  std::vector<HostileCase> c;
  // Traversal, absolute paths, symlinks out, and names the file system treats literally.
  c.push_back(fileCase("DotDotToSecret", "../secret.txt"));
  c.push_back(fileCase("DeepDotDotEtcPasswd", "../../../../../../../../etc/passwd"));
  c.push_back(fileCase("DotDotThroughFolder", "sub/../../secret.txt"));
  c.push_back(fileCase("DotDotAfterValidFile", "grid.png/../../secret.txt"));
  c.push_back(fileCase("AbsoluteEtcPasswd", "/etc/passwd"));
  c.push_back(fileCase("AbsoluteSecret", [](const CaseContext& ctx) { return ctx.secretPath; }));
  c.push_back(fileCase("AbsoluteInsideAssets", [](const CaseContext& ctx) { return ctx.assetsDir + "/grid.png"; }));
  c.push_back(fileCase("DoubleSlashRoot", "//etc/passwd"));
  c.push_back(fileCase("ProcSelfEnviron", "/proc/self/environ"));
  c.push_back(fileCase("DevZeroAbsolute", "/dev/zero"));
  c.push_back(fileCase("SymlinkToSecret", "link_to_secret.png"));
  c.push_back(fileCase("SymlinkedFolderOut", "link_to_outside/secret.txt"));
  c.push_back(fileCase("SymlinkToDevZero", "link_to_dev_zero.png"));
  c.push_back(fileCase("NulByteTruncation", std::string("grid.png\0/../../secret.txt", 26)));
  c.push_back(fileCase("NulByteOnly", std::string("\0", 1)));
  c.push_back(fileCase("UrlEncodedDotDot", "%2e%2e/secret.txt"));
  c.push_back(fileCase("UrlEncodedSlash", "..%2fsecret.txt"));
  c.push_back(fileCase("DoubleEncodedDotDot", "%252e%252e%252fsecret.txt"));
  c.push_back(fileCase("BackslashDotDot", "..\\secret.txt"));
  c.push_back(fileCase("FileUrl", "file:///etc/passwd"));
  c.push_back(fileCase("HttpUrl", "http://169.254.169.254/latest/meta-data"));
  c.push_back(fileCase("TildeHome", "~/.ssh/id_rsa"));
  c.push_back(fileCase("EmptyName", ""));
  c.push_back(fileCase("DotIsFolder", "."));
  c.push_back(fileCase("SubFolderNotFile", "sub"));
  c.push_back(fileCase("Fifo", "fifo.png"));
  c.push_back(fileCase("NameOf10kChars", std::string(10'000, 'a') + ".png"));
  c.push_back(fileCase("ComponentOf300Chars", std::string(300, 'b') + ".png"));
  c.push_back(fileCase("TenThousandDotDots", [](const CaseContext&) {
    std::string p;
    for (int i = 0; i < 10'000; ++i) p += "../";
    return p + "etc/passwd";
  }));
  c.push_back(fileCase("MissingFile", "no_such_texture.png"));
  c.push_back(fileCase("TextFileAsImage", "notes.txt"));
  c.push_back(fileCase("TruncatedPngFile", "truncated.png"));
  // Not expressible through nlohmann::json (it refuses to write invalid UTF-8): the raw text.
  c.push_back(textCase("InvalidUtf8Name", "asset-paths", [](const CaseContext&) {
    std::string text = validScene().dump();
    return text.replace(text.find("\"radius\":1"), 10, "\"radius\":1,\"file\":\"\xff\xfe.png\"");
  }, 400, "invalid-json"));
  c.push_back(meshFileCase("MeshDotDot", "../secret.obj"));
  c.push_back(meshFileCase("MeshAbsolute", "/etc/passwd"));
  c.push_back(meshFileCase("MeshSymlinkOut", "link_to_outside/secret.obj"));
  c.push_back(meshFileCase("MeshNotAMesh", "notes.txt"));

  // Data URIs.
  c.push_back(dataCase("DataNotADataUri", [] { return "http://example.com/x.png"; }));
  c.push_back(dataCase("DataNoComma", [] { return "data:image/png;base64"; }));
  c.push_back(dataCase("DataNotBase64", [] { return "data:image/png,rawbytes"; }));
  c.push_back(dataCase("DataTextHtml", [] { return "data:text/html;base64," + base64("<script>alert(1)</script>"); }));
  c.push_back(dataCase("DataSvg", [] { return "data:image/svg+xml;base64," + base64("<svg/>"); }));
  c.push_back(dataCase("DataBadBase64Chars", [] { return "data:image/png;base64,!!!!****"; }));
  c.push_back(dataCase("DataBadBase64Padding", [] { return "data:image/png;base64,iVBORw0KGgo=="; }));
  c.push_back(dataCase("DataBase64WithNul", [] { return std::string("data:image/png;base64,iVBO\0RKGgo", 32); }));
  c.push_back(dataCase("DataEmpty", [] { return "data:image/png;base64,"; }));
  c.push_back(dataCase("DataNotAnImage", [] { return "data:image/png;base64," + base64("this is not a png at all"); }));
  c.push_back(dataCase("DataTruncatedPng", [] { return "data:image/png;base64," + base64(gridPng().substr(0, 100)); }));
  c.push_back(dataCase("DataPngHeaderOnly", [] { return "data:image/png;base64," + base64(gridPng().substr(0, 8)); }));
  c.push_back(dataCase("DataPngAsJpeg", [] { return "data:image/jpeg;base64," + base64(gridPng().substr(0, 60)); }));
  c.push_back(dataCase("DataPng10GigaPixels", [] { return "data:image/png;base64," + base64(pngDeclaring(100'000, 100'000)); }));
  c.push_back(dataCase("DataPngMaxDimensions", [] {
    return "data:image/png;base64," + base64(pngDeclaring(0x7fffffffu, 0x7fffffffu));
  }));
  c.push_back(dataCase("DataPngZeroWidth", [] { return "data:image/png;base64," + base64(pngDeclaring(0, 16)); }));
  c.push_back(dataCase("DataHugeZeros", [] { return "data:image/png;base64," + std::string(8 << 20, 'A'); }));
  c.push_back(sceneCase("DataUriNotAString", "data-uris", [](json& s, const CaseContext&) {
    s["textures"] = {{"t", {{"type", "image"}, {"data", {1, 2, 3}}}}};
  }, "/textures/t/data"));
  return c;
}

}  // namespace specula::test::hostile
