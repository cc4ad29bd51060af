#include <gtest/gtest.h>
TEST(Placeholder,test_strand_set){}
