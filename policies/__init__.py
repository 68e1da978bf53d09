"""Shipped policies (learned ESEC models, their recordings and guards) as package data."""
