// Length units: parsing, guessing from a body height, formatting.

#include <autopose/common/exceptions.h>
#include <autopose/common/units.h>

#include <gtest/gtest.h>

TEST (Units, ParseKnownUnitsCaseInsensitive)
{
  EXPECT_EQ (autopose::parseLengthUnit ("m").to_millimetres, 1000.0);
  EXPECT_EQ (autopose::parseLengthUnit ("CM").to_millimetres, 10.0);
  EXPECT_EQ (autopose::parseLengthUnit ("mm").to_millimetres, 1.0);
  try {
    autopose::parseLengthUnit ("inch", "-unit");
    FAIL () << "inch accepted";
  }
  catch (const autopose::InputError& e) {
    EXPECT_NE (std::string (e.what ()).find ("-unit"), std::string::npos) << e.what ();
  }
}

TEST (Units, GuessFromBodyHeight)
{
  EXPECT_EQ (autopose::guessLengthUnit (1.66).name, "m");   // the default template
  EXPECT_EQ (autopose::guessLengthUnit (175.0).name, "cm");
  EXPECT_EQ (autopose::guessLengthUnit (1800.0).name, "mm");
  EXPECT_EQ (autopose::guessLengthUnit (0.17).name, "units");  // bodies_apose/13.obj
  EXPECT_EQ (autopose::guessLengthUnit (0.17).to_millimetres, 1.0);
}

TEST (Units, Format)
{
  EXPECT_EQ (autopose::formatLength (0.0123, autopose::parseLengthUnit ("m")), "12.3 mm");
  EXPECT_EQ (autopose::formatLength (2.0, autopose::parseLengthUnit ("cm"), 0), "20 mm");
  EXPECT_EQ (autopose::formatLength (0.0123, autopose::guessLengthUnit (0.17)), "0.0123 units");
}
