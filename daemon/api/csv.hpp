// CSV as RFC 4180 writes it (CRLF line ends; a field with a comma, quote, CR or LF quoted, its
// quotes doubled), made safe for spreadsheets: a field that starts with = + - @, a tab or a CR
// gets a leading apostrophe, so Excel or LibreOffice shows it as text and never runs it as a
// formula (CSV injection).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace roboclean::api {

// One field, neutralised and quoted as needed.
std::string csv_field(std::string_view value);
// One record: the fields joined by commas, ended by CRLF.
std::string csv_row(const std::vector<std::string>& fields);

}  // namespace roboclean::api
