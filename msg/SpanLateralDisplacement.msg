# Lateral displacement of the string, span by span, stamped with sim time.
std_msgs/Header header
SpanLateral[] spans
