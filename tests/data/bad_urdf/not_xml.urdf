This is not XML at all, just some text.
