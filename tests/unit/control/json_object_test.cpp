// SPDX-License-Identifier: MIT
#include "app/control/json_object.hpp"

#include <gtest/gtest.h>

namespace fabmark::control {
namespace {

TEST(JsonObject, ReadsStringsNumbersAndBooleans) {
  auto o = JsonObject::parse(R"( { "texture" : "gi\"raffe\u0041", "specular": -0.25e1, "compensation": false } )");
  ASSERT_TRUE(o) << o.status().c_str();
  ASSERT_EQ(o->members().size(), 3u);
  EXPECT_EQ(std::get<std::string>(o->find("texture")->value), "gi\"raffeA");
  auto utf8 = JsonObject::parse("{\"name\": \"caf\xc3\xa9 \xe2\x82\xac\"}");  // UTF-8 kept as it is
  ASSERT_TRUE(utf8) << utf8.status().c_str();
  EXPECT_EQ(std::get<std::string>(utf8->find("name")->value), "caf\xc3\xa9 \xe2\x82\xac");
  EXPECT_DOUBLE_EQ(std::get<double>(o->find("specular")->value), -2.5);
  EXPECT_FALSE(std::get<bool>(o->find("compensation")->value));
  EXPECT_EQ(o->find("image"), nullptr);
  auto empty = JsonObject::parse("{}");
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->members().empty());
}

TEST(JsonObject, RefusesWhatIsNotOneFlatObjectSayingWhere) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"", "the text ends where a JSON object ('{') was expected"},
      {"[1]", "a JSON object ('{') expected at byte 0, found '['"},
      {R"({"a": 1,})", "a key in quotes expected at byte 8, found '}'"},
      {R"({"a" 1})", "':' after a key expected at byte 5, found '1'"},
      {R"({"a": 01})", "',' or '}' expected at byte 7, found '1'"},
      {R"({"a": 1.})", "a digit after the decimal point expected at byte 8, found '}'"},
      {R"({"a": 1e})", "a digit in the exponent expected at byte 8, found '}'"},
      {R"({"a": 1e999})", "the number at byte 6 is too large"},
      {R"({"a": 1} x)", "the end of the body expected at byte 9, found 'x'"},
      {R"({"a": 1, "a": 2})", "the key \"a\" is given twice"},
      {R"({"a": [1]})", "\"a\": objects, arrays and null are not accepted"},
      {R"({"a": null})", "\"a\": objects, arrays and null are not accepted"},
      {R"({"a": "x)", "a string is not closed"},
      {"{\"a\": \"x\ny\"}", "a control character inside a string at byte 8"},
      {R"({"a": "\q"})", "an unknown escape \\q at byte 7"},
      {R"({"a": "\u00e9"})", "only escapes of ASCII characters are accepted"},
      {R"({"a": tru})", "a value expected at byte 6, found 't'"},
      {"{\"a\": \"x\xff\"}", "a string that is not UTF-8 at byte 8"},
      {"{\"a\": \"\xc3\"}", "a string that is not UTF-8 at byte 7"},
      {"{\xc3\xa9: 1}", "a key in quotes expected at byte 1, found '?'"},
  };
  for (const Case& c : cases) {
    auto o = JsonObject::parse(c.text);
    ASSERT_FALSE(o) << c.text;
    EXPECT_NE(std::string(o.status().c_str()).find(c.message), std::string::npos)
        << c.text << " -> " << o.status().c_str();
  }
}

TEST(JsonObject, ABodyOverTheLimitIsRefusedBeforeItIsRead) {
  const std::string big = "{\"a\": \"" + std::string(JsonObject::kMaxBytes, 'x') + "\"}";
  auto o = JsonObject::parse(big);
  ASSERT_FALSE(o);
  EXPECT_EQ(o.status().code(), ErrorCode::out_of_range);
  EXPECT_NE(std::string(o.status().c_str()).find("at most 4096"), std::string::npos);
}

}  // namespace
}  // namespace fabmark::control
