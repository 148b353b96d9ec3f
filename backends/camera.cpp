// Written with issue 5.
