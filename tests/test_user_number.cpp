// The number rule shared by problem files and the command line, and the escaping of user
// bytes in messages (io/user_number.h): planted inputs with known answers.
#include <boost/test/unit_test.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "tubecert/io/user_number.h"

using namespace tubecert;
using io::printable;
using io::read_user_integer;
using io::read_user_number;

BOOST_AUTO_TEST_CASE(numbers_are_read_exactly_or_refused_with_the_reason) {
  BOOST_TEST((*read_user_number("0.2").value == Rational(1, 5)));
  BOOST_TEST((*read_user_number("1/3").value == Rational(1, 3)));
  BOOST_TEST((*read_user_number("-2.5e-3").value == Rational(-1, 400)));
  BOOST_TEST((*read_user_number("0").value == 0));
  BOOST_TEST((*read_user_number("1e308").value == Rational(mpz_class("1" + std::string(308, '0')))));
  for (const char* bad : {"", "nan", "inf", "0x10", "1_000", "1.2.3", "--1", "1e"}) {
    const io::UserNumber u = read_user_number(bad);
    BOOST_TEST(!u.value, bad);
    BOOST_TEST(u.expected.find("a number (such as") == 0, bad << ": " << u.expected);
  }
  // Beyond double, either way (the simulations run in double): refused, not rounded to 0 or inf.
  for (const char* outside : {"1e400", "-1e309", "1e-400", "5e-324", "1e-308"}) {
    const io::UserNumber u = read_user_number(outside);
    BOOST_TEST(!u.value, outside);
    BOOST_TEST(u.expected.find("double can hold") != std::string::npos, outside);
  }
  BOOST_TEST(read_user_number("2.3e-308").value.has_value());  // just above DBL_MIN ≈ 2.225e-308
  const std::string long_number = "0." + std::string(io::kMaxNumberChars - 2, '1');
  BOOST_TEST(read_user_number(long_number).value.has_value());  // exactly at the limit
  const io::UserNumber too_long = read_user_number(long_number + "1");
  BOOST_TEST(!too_long.value);
  BOOST_TEST(too_long.expected.find("at most 64 characters") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(integers_are_whole_and_in_range) {
  BOOST_TEST(*read_user_integer("1e3", 0, 5000).value == 1000);
  BOOST_TEST(*read_user_integer("8/2", 0, 5000).value == 4);
  BOOST_TEST(*read_user_integer("-7", -10, 10).value == -7);
  BOOST_TEST(!read_user_integer("2.5", 0, 10).value);
  BOOST_TEST(!read_user_integer("11", 0, 10).value);
  BOOST_TEST(!read_user_integer("-1", 0, 10).value);
  constexpr std::int64_t lo = std::numeric_limits<std::int64_t>::min(), hi = std::numeric_limits<std::int64_t>::max();
  BOOST_TEST(*read_user_integer("9223372036854775807", lo, hi).value == hi);
  BOOST_TEST(*read_user_integer("-9223372036854775808", lo, hi).value == lo);
  BOOST_TEST(!read_user_integer("9223372036854775808", lo, hi).value);  // one past: not wrapped
  BOOST_TEST(read_user_integer("11", 0, 10).expected == "an integer from 0 to 10");
}

BOOST_AUTO_TEST_CASE(user_bytes_are_shown_escaped_and_cut) {
  BOOST_TEST(printable("plain text") == "plain text");
  BOOST_TEST(printable("θ ξ ℓ1 😀") == "θ ξ ℓ1 😀");           // valid UTF-8 of 2, 3 and 4 bytes stays
  BOOST_TEST(printable("a\xff" "b") == "a\\xFFb");            // a stray byte
  BOOST_TEST(printable("new\nline\t") == "new\\x0Aline\\x09");  // control characters
  BOOST_TEST(printable("\xc0\xaf") == "\\xC0\\xAF");           // an overlong '/'
  BOOST_TEST(printable("\xed\xa0\x80") == "\\xED\\xA0\\x80");  // a UTF-16 surrogate
  BOOST_TEST(printable("\xe2\x82") == "\\xE2\\x82");           // a truncated sequence
  BOOST_TEST(printable("\xf4\x90\x80\x80") == "\\xF4\\x90\\x80\\x80");  // beyond U+10FFFF
  BOOST_TEST(printable(std::string(100, 'x'), 10) == std::string(10, 'x') + "… (100 bytes in all)");
  BOOST_TEST(printable("abc", 3) == "abc");  // exactly at the cut: nothing said
}
