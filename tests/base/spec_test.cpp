// Spec strings and their reader: what a reader is asked for is recorded
// (key, type, default, doc) so that listings are made from the one
// declaration, and keys never asked for are refused with the known ones.
#include <gtest/gtest.h>

#include "base/error.h"
#include "base/spec.h"

namespace pmlab {
namespace {

TEST(SpecReader, RecordsEveryParameterAskedWithTypeDefaultAndDoc) {
  SpecReader r(parse_spec("thing:b=3"));
  EXPECT_EQ(r.number("a", 0.5, "a number"), 0.5);
  EXPECT_EQ(r.integer("b", 10, "an integer"), 3);
  EXPECT_EQ(r.unsigned_integer("c", 7), 7u);
  EXPECT_EQ(r.string("d", "x", "a word"), "x");
  EXPECT_EQ(r.integer("b", 99), 3);  // asked twice: recorded once, as first declared
  ASSERT_EQ(r.asked().size(), 4u);
  const SpecParam& a = r.asked()[0];
  EXPECT_EQ(a.key, "a");
  EXPECT_EQ(a.type, "number");
  EXPECT_EQ(a.fallback, "0.5");
  EXPECT_EQ(a.doc, "a number");
  EXPECT_EQ(r.asked()[1].type, "integer");
  EXPECT_EQ(r.asked()[1].fallback, "10");
  EXPECT_EQ(r.asked()[1].doc, "an integer");
  EXPECT_EQ(r.asked()[2].type, "unsigned");
  EXPECT_EQ(r.asked()[2].doc, "");
  EXPECT_EQ(r.asked()[3].fallback, "x");
  EXPECT_TRUE(r.unasked().empty());
  r.finish();
}

TEST(SpecReader, FinishRefusesWhatWasNotAskedListingTheKnownKeys) {
  SpecReader r(parse_spec("thing:leaf=3,leaves=4"));
  r.integer("leaf", 10);
  ASSERT_EQ(r.unasked().size(), 1u);
  EXPECT_EQ(r.unasked()[0].first, "leaves");
  try {
    r.finish();
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter 'leaves' for thing (known: leaf)"),
              std::string::npos)
        << e.what();
  }
  SpecReader none(parse_spec("brute:x=1"));
  EXPECT_THROW(none.finish(), UsageError);
}

}  // namespace
}  // namespace pmlab
