"""Screens over the main one: confirmations, the approval of a goto file, help, the glider picker."""
