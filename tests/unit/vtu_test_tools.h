// Reads back the VTU files deal.II writes (DataOutBase::write_vtu with its
// default zlib compression): the points and every named point data array,
// decoded independently of deal.II (base64, then zlib block by block), so
// that a test can compare a snapshot's values with the solver's own.
#ifndef elastosph_tests_vtu_test_tools_h
#define elastosph_tests_vtu_test_tools_h

#include <zlib.h>

#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace elastosph_test
{
  struct VtuArray
  {
    unsigned int        n_components = 1;
    std::vector<double> values; // point-major: values[p * n_components + c]
  };

  struct VtuFile
  {
    unsigned int                    n_points = 0;
    VtuArray                        points; // always 3 components
    std::map<std::string, VtuArray> point_data;
  };

  inline std::vector<unsigned char>
  decode_base64(const std::string &text)
  {
    static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::vector<unsigned char> bytes;
    unsigned int               buffer = 0, bits = 0;
    for (const char c : text)
      {
        if (c == '=')
          break;
        const auto k = alphabet.find(c);
        if (k == std::string::npos)
          throw std::runtime_error(std::string("not base64: '") + c + "'");
        buffer = (buffer << 6) | static_cast<unsigned int>(k);
        bits += 6;
        if (bits >= 8)
          {
            bits -= 8;
            bytes.push_back(static_cast<unsigned char>(buffer >> bits));
          }
      }
    return bytes;
  }

  // One binary DataArray: a base64 header (uint32: blocks, block size, last
  // block size, compressed sizes), then the base64 of the compressed
  // blocks, each inflated to Float32 (or whatever 'type' says) values.
  inline std::vector<double>
  decode_data_array(const std::string &type, const std::string &payload)
  {
    std::string text;
    for (const char c : payload)
      if (!std::isspace(static_cast<unsigned char>(c)))
        text += c;
    const auto    first = decode_base64(text.substr(0, 8));
    std::uint32_t n_blocks;
    std::memcpy(&n_blocks, first.data(), 4);
    const std::size_t header_bytes = 4 * (3 + n_blocks);
    const std::size_t header_chars = 4 * ((header_bytes + 2) / 3);
    const auto        header = decode_base64(text.substr(0, header_chars));
    std::vector<std::uint32_t> h(3 + n_blocks);
    std::memcpy(h.data(), header.data(), header_bytes);
    const auto                 data = decode_base64(text.substr(header_chars));
    std::vector<unsigned char> raw;
    std::size_t                offset = 0;
    for (std::uint32_t b = 0; b < n_blocks; ++b)
      {
        uLongf size = (b + 1 == n_blocks && h[2] > 0) ? h[2] : h[1];
        std::vector<unsigned char> block(size);
        if (uncompress(block.data(), &size, data.data() + offset, h[3 + b]) !=
            Z_OK)
          throw std::runtime_error("zlib could not inflate a VTU block");
        raw.insert(raw.end(), block.begin(), block.begin() + size);
        offset += h[3 + b];
      }
    std::vector<double> values;
    if (type == "Float32")
      for (std::size_t i = 0; i + 4 <= raw.size(); i += 4)
        {
          float f;
          std::memcpy(&f, raw.data() + i, 4);
          values.push_back(f);
        }
    else if (type == "Float64")
      for (std::size_t i = 0; i + 8 <= raw.size(); i += 8)
        {
          double f;
          std::memcpy(&f, raw.data() + i, 8);
          values.push_back(f);
        }
    else
      throw std::runtime_error("unexpected DataArray type " + type);
    return values;
  }

  // The points and the named point data of one .vtu file (one piece).
  inline VtuFile
  read_vtu(const std::string &file_name)
  {
    std::ifstream in(file_name);
    if (!in)
      throw std::runtime_error("cannot open " + file_name);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    VtuFile           vtu;
    std::smatch       m;
    if (!std::regex_search(text, m, std::regex("NumberOfPoints=\"(\\d+)\"")))
      throw std::runtime_error(file_name + " has no NumberOfPoints");
    vtu.n_points = std::stoul(m[1]);
    // Found by hand, not by one regex: libstdc++'s std::regex recurses
    // per character and overflows the stack on long payloads.
    const std::regex name("Name=\"([^\"]*)\"");
    const std::regex type("type=\"([^\"]*)\"");
    const std::regex components("NumberOfComponents=\"(\\d+)\"");
    const auto       points_at  = text.find("<Points>");
    const auto       points_end = text.find("</Points>");
    const auto       data_at    = text.find("<PointData");
    for (std::size_t at = text.find("<DataArray"); at != std::string::npos;
         at             = text.find("<DataArray", at + 1))
      {
                    const auto        close      = text.find('>', at);
                    const auto        end        = text.find("</DataArray>", close);
                    const std::string attributes = text.substr(at, close - at);
                    if (attributes.find("format=\"binary\"") == std::string::npos)
          continue;
        std::smatch a;
                    VtuArray    values;
                    if (std::regex_search(attributes, a, components))
          values.n_components = std::stoul(a[1]);
        std::regex_search(attributes, a, type);
                    const std::string kind    = a[1];
                    const std::string payload = text.substr(close + 1, end - close - 1);
                    if (at > points_at && at < points_end)
          {
                        values.values = decode_data_array(kind, payload);
                        vtu.points    = values;
          }
        else if (data_at != std::string::npos && at > data_at &&
                 std::regex_search(attributes, a, name))
          {
                        const std::string key = a[1];
                        values.values         = decode_data_array(kind, payload);
                        vtu.point_data[key]   = values;
          }
      }
    return vtu;
  }
} // namespace elastosph_test

#endif
