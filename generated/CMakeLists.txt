# Generated dynamics headers: added by the code generator issue.
