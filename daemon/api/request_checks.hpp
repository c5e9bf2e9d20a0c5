// What HttpApi checks of a request before any handler runs and before the body is read (httplib's
// pre-routing hook): sizes, encodings, UTF-8 and the Host header. Limits are in README.md.
#pragma once

#include <httplib.h>

#include <optional>

#include "daemon/api/api_settings.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/host_check.hpp"

namespace roboclean::api {

// The refusal for @p req, or nullopt when it may go on. @p hosts null: no Host check (the Unix
// socket, which file permissions guard and no browser reaches).
std::optional<ApiReply> check_request(const httplib::Request& req, const RequestLimits& limits,
                                      const HostCheck* hosts);

}  // namespace roboclean::api
