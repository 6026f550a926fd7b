#pragma once
// The Embree version Specula is built against (RTC_VERSION_STRING of its headers, e.g. "3.13.5"),
// for layers that must not include Embree themselves.
namespace specula {

const char* embreeVersion();

}  // namespace specula
