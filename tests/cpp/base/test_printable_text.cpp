#include "infermod/base/printable_text.h"

#include <gtest/gtest.h>

#include <string>

using namespace infermod;

TEST(PrintableText, PlainTextAndUtf8PassUnchanged) {
  EXPECT_EQ(printable("normal_x"), "normal_x");
  EXPECT_EQ(printable("caf\xC3\xA9 \xE2\x82\xAC"), "caf\xC3\xA9 \xE2\x82\xAC");  // é and the euro sign
  EXPECT_TRUE(is_valid_utf8("caf\xC3\xA9"));
}

TEST(PrintableText, BadBytesAndControlCharactersAreEscaped) {
  EXPECT_EQ(printable(std::string("x\xFFy")), "x\\xFFy");
  EXPECT_EQ(printable(std::string("a\tb\x01", 4)), "a\\x09b\\x01");
  EXPECT_EQ(printable(std::string("\0z", 2)), "\\x00z");
  EXPECT_EQ(printable("back\\slash"), "back\\\\slash");
  // A lone continuation byte, a truncated sequence, an overlong '/', a surrogate: none is UTF-8.
  EXPECT_EQ(printable(std::string("\x80")), "\\x80");
  EXPECT_EQ(printable(std::string("\xE2\x82")), "\\xE2\\x82");
  EXPECT_EQ(printable(std::string("\xC0\xAF")), "\\xC0\\xAF");
  EXPECT_FALSE(is_valid_utf8(std::string("\xED\xA0\x80")));
  EXPECT_FALSE(is_valid_utf8(std::string("\xF4\x90\x80\x80")));  // past U+10FFFF
}

TEST(PrintableText, LongTextIsCutAtTheCharacterLimit) {
  const std::string line(100000, '7');
  const std::string shown = printable(line);
  EXPECT_EQ(shown, std::string(80, '7') + "...");
  EXPECT_EQ(printable("abcdef", 3), "abc...");
  EXPECT_EQ(printable("abc", 3), "abc");
  EXPECT_EQ(printable(line, 0).size(), line.size());
  // Characters, not bytes: a two-byte letter counts once.
  EXPECT_EQ(printable("\xC3\xA9\xC3\xA9\xC3\xA9", 2), "\xC3\xA9\xC3\xA9...");
}

TEST(PrintableText, Utf8SafeEscapesOnlyWhatPythonCouldNotDecode) {
  EXPECT_EQ(utf8_safe(std::string("line 1:\n\tx\xFE")), "line 1:\n\tx\\xFE");
  EXPECT_EQ(utf8_safe("C:\\data \xC3\xA9"), "C:\\data \xC3\xA9");
  EXPECT_TRUE(is_valid_utf8(utf8_safe(std::string("\xC0\xC1\xF5\xFF\x80"))));
}
