//! Safe wrapper around Ipopt (filled in by the ipopt work).
